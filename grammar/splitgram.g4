// The splitgram split-grammar language. Its syntax follows Esri CityEngine's CGA
// wherever CGA has the construct. This grammar only recognises text: names of
// operations, axes and selectors are plain identifiers that the checker resolves.
// Generated at build time with Debian's antlr4 (4.7.2); its types never leave
// compiler/parse/.
grammar splitgram;

file
    : item* EOF
    ;

item
    : versionDecl
    | importDecl
    | attrDecl
    | constDecl
    | functionDecl
    | ruleDecl
    | styleDecl
    ;

versionDecl
    : VERSION STRING
    ;

// `import name : "file.sg"` (CGA) and `import "file.sg"` (merge into this file).
// As in CGA, attrs of this file propagate to same-named attrs of the imported
// one; `(a, b)` after the path protects those, `()` protects all, and
// `(a = expr)` sets one.
importDecl
    : annotation* IMPORT (ID ':')? STRING (LPAREN (importArg (',' importArg)*)? RPAREN)?
    ;

importArg
    : ID ('=' expr)?
    ;

// CGA styles (`style Winter`) are accepted and ignored with a warning.
styleDecl
    : STYLE ID
    ;

attrDecl
    : annotation* ATTR ID '=' valueExpr
    ;

constDecl
    : annotation* CONST ID '=' valueExpr
    ;

// `f(a, b) = ...`, and CGA's function without parameters, `f = ...`.
functionDecl
    : annotation* ID ('(' params? ')')? withClause? '=' valueExpr
    ;

// CGA values may choose by cases or by chance, nested (`case a > 500 : 20% : 200
// else : 100 else : 50`), wherever a value stands on its own: attr, const and
// function values, operation and call arguments, parentheses.
valueExpr
    : (CASE expr ':' valueExpr)+ ELSE ':' valueExpr     # caseValue
    | expr chanceRest?                                  # plainValue
    ;

// The rest of `30% : a 20% : b else : c` after its first percentage (factored
// out so that choosing it needs no lookahead past the expression). Later
// percentages are a number, a name or parenthesized: one that could start with
// `+` or `-` would make every `a + b` look ahead to the end of the value.
chanceRest
    : '%' ':' valueExpr (chanceOdds '%' ':' valueExpr)* ELSE ':' valueExpr
    ;

chanceOdds
    : NUMBER
    | valueName
    | '(' expr ')'
    ;

ruleDecl
    : annotation* ID ('(' params? ')')? withClause? ARROW body
    ;

// CGA local variables: `Lot with (h := rand(10, 20); w := h / 2) --> ...`,
// evaluated once when the rule is entered (or the function called), in order.
withClause
    : WITH '(' localVar ((';' | ',') localVar)* ';'? ')'
    ;

localVar
    : paramName ':=' valueExpr
    ;

params
    : paramName (',' paramName)*
    ;

// Keywords that only start a declaration may still name parameters and values
// (`facadeColor(style) = ...`).
paramName
    : ID
    | STYLE
    | VERSION
    | IMPORT
    | WITH
    ;

annotation
    : '@' ID ('(' (annotationArg (',' annotationArg)*)? ')')?
    ;

annotationArg
    : (ID '=')? expr
    ;

// A rule body: an operation sequence, or case / stochastic branches whose bodies
// may themselves branch.
body
    : caseBranch+ elseBranch            # caseBody
    | stochasticBranch+ elseBranch?     # stochasticBody
    | sequence                          # sequenceBody
    ;

caseBranch
    : CASE expr ':' body
    ;

stochasticBranch
    : expr '%' ':' body
    ;

elseBranch
    : ELSE ':' body
    ;

sequence
    : element*
    ;

element
    : NIL                                              # nilElement
    | '[' element* ']'                                 # pushElement
    | name '(' arguments? ')' '{' parts '}' STAR?      # blockOperation
    | name ('(' arguments? ')')? DOT?                  # callElement
    ;

name
    : ID
    | QID
    ;

valueName
    : name
    | STYLE
    | VERSION
    | IMPORT
    | WITH
    ;

parts
    : part ('|' part)*
    ;

// A group without `*` is its parts written once (CGA allows the braces). A
// bare part, a body without a size or selector, is the block of
// `scatter(...) { Tree }` and `inline { ... }`.
part
    : '{' parts '}' STAR?                  # repeatGroupPart
    | TILDE expr ':' body                  # floatingPart
    | REL expr ':' body                    # relativePart
    | expr ':' body                        # plainPart
    | expr '=' body                        # mergedPart
    | element+                             # barePart
    ;

arguments
    : argument (',' argument)*
    ;

// `~x` is CGA's approximate value (`tileUV(0, ~14, 0)`).
argument
    : REL expr                             # relativeArgument
    | TILDE expr                           # floatingArgument
    | valueExpr                            # plainArgument
    ;

expr
    : '(' valueExpr ')'                                # parenExpr
    | valueName '(' (valueExpr (',' valueExpr)*)? ')' '{' compValue ('|' compValue)* '}'  # compFunctionExpr
    | valueName '(' (valueExpr (',' valueExpr)*)? ')'  # callExpr
    | expr '[' expr (',' expr)? ']'                    # indexExpr
    | '[' (arrayRow (';' arrayRow)*)? ']'              # arrayExpr
    | op=('-' | '!' | '+') expr                        # unaryExpr
    | expr op=('*' | '/' | '%') expr                   # binaryExpr
    | expr op=('+' | '-') expr                         # binaryExpr
    | expr op=('<' | '<=' | '>' | '>=') expr           # binaryExpr
    | expr op=('==' | '!=') expr                       # binaryExpr
    | expr op='&&' expr                                # binaryExpr
    | expr op='||' expr                                # binaryExpr
    | <assoc=right> expr '?' expr ':' expr             # ternaryExpr
    | NUMBER                                           # numberExpr
    | STRING                                           # stringExpr
    | (TRUE | FALSE)                                   # boolExpr
    | valueName                                        # nameExpr
    ;

// CGA's comp function, `comp(fe) { street.front : 5 | all : 2 }`: one value
// per face or edge, from the first selector that takes it.
compValue
    : expr (':' | '=') valueExpr
    ;

// CGA arrays: `[1, 2, 3]`, rows separated by `;` (`[1, 2; 3, 4]`), `[]` empty.
arrayRow
    : expr (',' expr)*
    ;

VERSION : 'version';
IMPORT  : 'import';
STYLE   : 'style';
WITH    : 'with';
ATTR    : 'attr';
CONST   : 'const';
CASE    : 'case';
ELSE    : 'else';
NIL     : 'NIL';
TRUE    : 'true';
FALSE   : 'false';
ARROW   : '-->';
LPAREN  : '(';
RPAREN  : ')';
STAR    : '*';
TILDE   : '~';
REL     : '\'';

NUMBER
    : DIGIT+ ('.' DIGIT*)? EXPONENT?
    | '.' DIGIT+ EXPONENT?
    ;

fragment DIGIT    : [0-9];
fragment EXPONENT : [eE] [+-]? DIGIT+;
fragment IDSTART  : [a-zA-Z_];
fragment IDPART   : [a-zA-Z_0-9];

// A qualified name such as `scope.sx` or `facade.Window` is one token, so that a
// leaf written `Wall.` (an identifier followed by a dot) is never confused with it.
QID : IDSTART IDPART* ('.' IDSTART IDPART*)+;
ID  : IDSTART IDPART*;
DOT : '.';

STRING
    : '"' (~["\\\r\n] | '\\' ~[\r\n])* '"'
    ;

UNTERMINATED_STRING
    : '"' (~["\\\r\n] | '\\' ~[\r\n])*
    ;

LINE_COMMENT  : '//' ~[\r\n]* -> channel(HIDDEN);
HASH_COMMENT  : '#' ~[\r\n]* -> channel(HIDDEN);
// A block comment left open runs to the end of the file; the parser fence reports it.
BLOCK_COMMENT : '/*' .*? ('*/' | EOF) -> channel(HIDDEN);
WS : [ \t\r\n\f]+ -> channel(HIDDEN);

// Any other character becomes a token the parser rejects with a located error.
ERROR_CHAR : .;

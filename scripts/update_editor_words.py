#!/usr/bin/env python3
"""Rewrites the operation and built-in word lists of the VS Code grammar
(editors/vscode/syntaxes/splitgram.tmLanguage.json) from compiler/ir/*.def, so
that highlighting knows every name the checker does. Run after adding one;
tests/unit/lsp_test.cpp (VsCode.HighlightingKnowsEveryOperationAndBuiltin)
fails until then."""
import pathlib
import re

root = pathlib.Path(__file__).resolve().parent.parent


def names(def_file, macro):
    text = (root / "compiler" / "ir" / def_file).read_text()
    return re.findall(r'^' + macro + r'\(\w+, "([^"]+)"', text, re.M)


grammar = root / "editors" / "vscode" / "syntaxes" / "splitgram.tmLanguage.json"
text = grammar.read_text()
for scope, words in (("entity.name.function.operation.splitgram", names("operations.def", "OPERATION")),
                     ("support.function.builtin.splitgram", names("builtins.def", "BUILTIN"))):
    pattern = re.compile(r'("name": "' + re.escape(scope) + r'", "match": "\\\\b\()[^)]*(\))')
    text, n = pattern.subn(lambda m: m.group(1) + "|".join(words) + m.group(2), text)
    assert n == 1, scope
grammar.write_text(text)

# grammar/splitgram.g4 -> generated C++ in the build folder (never in the source tree).
set(SG_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(SG_GEN_SOURCES
  ${SG_GEN_DIR}/splitgramLexer.cpp
  ${SG_GEN_DIR}/splitgramParser.cpp
  ${SG_GEN_DIR}/splitgramVisitor.cpp
  ${SG_GEN_DIR}/splitgramBaseVisitor.cpp)
add_custom_command(
  OUTPUT ${SG_GEN_SOURCES}
  COMMAND ${ANTLR4_TOOL} -Dlanguage=Cpp -visitor -no-listener -Xexact-output-dir -o ${SG_GEN_DIR}
          ${PROJECT_SOURCE_DIR}/grammar/splitgram.g4
  DEPENDS ${PROJECT_SOURCE_DIR}/grammar/splitgram.g4
  COMMENT "Generating the splitgram parser with ANTLR")

# Debian's ANTLR 4.9 umbrella header includes misc/InterpreterDataReader.h,
# which clang rejects (a deleted default constructor); nothing here uses it,
# so a copy of the umbrella header without it comes first on the include path.
file(READ ${ANTLR4_INCLUDE_DIR}/antlr4-runtime.h SG_ANTLR_UMBRELLA)
string(REPLACE "#include \"misc/InterpreterDataReader.h\"" "" SG_ANTLR_UMBRELLA "${SG_ANTLR_UMBRELLA}")
file(WRITE ${SG_GEN_DIR}/shim/antlr4-runtime.h "${SG_ANTLR_UMBRELLA}")

# The parser fence: the only target that sees ANTLR headers.
add_library(sg_parse STATIC parse/parse.cpp ${SG_GEN_SOURCES})
target_include_directories(sg_parse PRIVATE ${SG_GEN_DIR} ${SG_GEN_DIR}/shim ${ANTLR4_INCLUDE_DIR})
target_include_directories(sg_parse PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(sg_parse PRIVATE -Wno-unused-parameter -Wno-attributes)
target_link_libraries(sg_parse PUBLIC sg_base antlr4_static)

add_library(sg_base STATIC base/source.cpp base/project.cpp base/diagnostics.cpp ast/ast.cpp ast/ast_dump.cpp ast/ast_print.cpp)
target_include_directories(sg_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_base PUBLIC fmt::fmt nlohmann_json::nlohmann_json)

# The stdlib, embedded: regenerated whenever a module changes.
file(GLOB SG_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.sg)
set(SG_STDLIB_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/stdlib_modules.cpp)
# The list travels with | between files: a ; would split the command line.
string(REPLACE ";" "|" SG_STDLIB_ARG "${SG_STDLIB_FILES}")
add_custom_command(
  OUTPUT ${SG_STDLIB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SG_STDLIB_CPP} -DFILES=${SG_STDLIB_ARG} -P ${CMAKE_CURRENT_SOURCE_DIR}/stdlib/embed.cmake
  DEPENDS ${SG_STDLIB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/stdlib/embed.cmake
  COMMENT "Embedding the splitgram stdlib"
  VERBATIM)

add_library(sg_compiler STATIC
  check/check.cpp check/check_decls.cpp check/check_exprs.cpp check/check_bodies.cpp check/check_analyses.cpp
  check/cga_names.cpp check/cga_coverage.cpp ir/ir.cpp ir/eval.cpp ir/eval_strings.cpp ${SG_STDLIB_CPP})
target_link_libraries(sg_compiler PUBLIC sg_parse sg_base)

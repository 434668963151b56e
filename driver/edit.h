// `splitgram edit`: the editing operations of guided proceduralization
// (Demir & Aliaga, §5.5) on grammar text: push-pull through an attr (--set),
// a new start shape (--scope, --lot), replicate/join (--count), copy-paste
// (--replace). The output is canonical text that checks (docs/extractor.md).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace sg {

struct EditArgs {
  std::string grammar;
  std::string output;
  std::vector<std::string> set;      // NAME=VALUE
  std::string scope;                 // WxHxD (a recorded lot is stretched to W x D)
  std::string lot;                   // "x,z x,z ...": the new @StartLot
  std::vector<std::string> count;    // NAME=N: an integer attr, or the repeat() rows that place rule NAME
  std::vector<std::string> replace;  // RULE=OTHER: RULE's body becomes OTHER's
};

// Exit 0 when written; 1 when the grammar (or the edited grammar) does not
// check, nothing written; 2 on usage errors (unknown names, bad values).
int RunEdit(const EditArgs& a, std::ostream& out, std::ostream& err);

}  // namespace sg

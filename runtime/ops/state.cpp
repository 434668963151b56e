// set and print.

#include <algorithm>
#include <memory>

#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

// set(attr, value): the attr's value for this shape and its successors.
bool Set(OpCall& op) {
  Value v = op.w.Eval(*op.in.args[1].value, op.ctx);
  if (!op.Check()) return false;
  auto attrs = op.cur.set_attrs ? std::make_shared<std::vector<std::pair<uint32_t, Value>>>(*op.cur.set_attrs)
                                : std::make_shared<std::vector<std::pair<uint32_t, Value>>>();
  auto index = static_cast<uint32_t>(op.in.args[0].keyword);
  auto it = std::find_if(attrs->begin(), attrs->end(), [&](const auto& kv) { return kv.first == index; });
  if (it != attrs->end()) {
    it->second = std::move(v);
  } else {
    attrs->emplace_back(index, std::move(v));
  }
  op.cur.set_attrs = std::move(attrs);
  return true;
}

bool Print(OpCall& op) {
  Value v = op.w.Eval(*op.in.args[0].value, op.ctx);
  if (!op.Check()) return false;
  op.w.log().push_back(v.ToString());
  return true;
}

}  // namespace ops

}  // namespace sg::interp

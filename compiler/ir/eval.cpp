#include "compiler/ir/eval.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

namespace sg::ir {

namespace {

constexpr double kDeg = M_PI / 180.0;

EvalResult Ok(Value v) { return {std::move(v), {}}; }
EvalResult Fail(std::string msg) { return {Value::Float(0), std::move(msg)}; }

bool Numeric(const Value& v) { return v.type == Type::Float || v.type == Type::Bool; }

std::string ShapeText(const Array& a) { return fmt::format("{}x{}", a.rows, a.columns); }

}  // namespace

Type ItemType(ExprOp op, Type l, Type r) {
  switch (op) {
    case ExprOp::Lt:
    case ExprOp::Le:
    case ExprOp::Gt:
    case ExprOp::Ge:
    case ExprOp::Eq:
    case ExprOp::Ne:
    case ExprOp::Not:
      return Type::Bool;
    case ExprOp::Add:
      return l == Type::String || r == Type::String ? Type::String : Type::Float;
    default:
      return Type::Float;
  }
}

namespace {

bool SameArray(const Array& x, const Array& y) {
  if (x.rows != y.rows || x.columns != y.columns) return false;
  for (size_t i = 0; i < x.items.size(); ++i) {
    Value pair[2] = {x.items[i], y.items[i]};
    if (!ApplyOperator(ExprOp::Eq, pair, 2).value.truthy()) return false;
  }
  return true;
}

// An operator on arrays: `==` and `!=` compare whole arrays; the others apply
// item by item, to two arrays of one size or to an array and a single value.
EvalResult ArrayOperator(ExprOp op, const Value* a, size_t n) {
  if (op == ExprOp::And || op == ExprOp::Or) {
    return Fail(fmt::format("operator `{}` needs bools, not arrays", op == ExprOp::And ? "&&" : "||"));
  }
  if (op == ExprOp::Eq || op == ExprOp::Ne) {
    bool eq = a[0].arr && a[1].arr && a[0].type == a[1].type && SameArray(*a[0].arr, *a[1].arr);
    return Ok(Value::Bool(op == ExprOp::Eq ? eq : !eq));
  }
  const Array* shape = a[0].arr ? a[0].arr.get() : a[1].arr.get();
  if (n == 2 && a[0].arr && a[1].arr && (a[0].arr->rows != a[1].arr->rows || a[0].arr->columns != a[1].arr->columns)) {
    return Fail(fmt::format("the arrays have different sizes ({} and {})", ShapeText(*a[0].arr), ShapeText(*a[1].arr)));
  }
  auto item = [](const Value& v) { return v.arr ? ElementOf(v.type) : v.type; };
  Type element = ItemType(op, item(a[0]), n == 2 ? item(a[1]) : Type::Float);
  std::vector<Value> items;
  items.reserve(shape->items.size());
  for (size_t i = 0; i < shape->items.size(); ++i) {
    Value pair[2];
    for (size_t k = 0; k < n; ++k) pair[k] = a[k].arr ? a[k].arr->items[i] : a[k];
    EvalResult r = ApplyOperator(op, pair, n);
    if (!r.ok()) return r;
    items.push_back(std::move(r.value));
  }
  return Ok(Value::MakeArray(element, shape->rows, std::move(items)));
}

// A whole number usable as an index into `size` items, or an error.
bool ToIndex(const Value& v, size_t size, size_t& out, std::string& error) {
  if (!Numeric(v) || !std::isfinite(v.num)) {
    error = fmt::format("an array index must be a number, not {}", v.arr ? TypeName(v.type) : v.ToString());
    return false;
  }
  double i = std::trunc(v.num);
  if (i < 0 || i >= static_cast<double>(size)) {
    error = fmt::format("index {} is outside the array ({} item{})", v.ToString(), size, size == 1 ? "" : "s");
    return false;
  }
  out = static_cast<size_t>(i);
  return true;
}

Value ConvertItem(const Value& v, Type to) {
  Value one = v;
  BuiltinKind b = to == Type::Float ? BuiltinKind::ToFloat : to == Type::Bool ? BuiltinKind::ToBool : BuiltinKind::Str;
  return ApplyBuiltin(b, &one, 1).value;
}

}  // namespace

EvalResult MakeArrayValue(const Value* items, size_t n, uint32_t rows) {
  // Joining arrays in a recursive function doubles them at each call: bounded.
  size_t total = 0;
  for (size_t i = 0; i < n; ++i) total += items[i].arr ? items[i].arr->items.size() : 1;
  if (total > kMaxArrayItems) {
    return Fail(fmt::format("this array would have {} items, more than the limit of {}", total, kMaxArrayItems));
  }
  std::vector<Value> out;
  Type element = Type::Any;
  for (size_t i = 0; i < n; ++i) {
    const Value& v = items[i];
    if (v.arr && (rows > 1 || v.arr->rows > 1)) {
      // `[a, b]` with arrays joins them, for one-row arrays in a one-row literal.
      return Fail(fmt::format("item {} is a {} array; only single values and one-row arrays can be joined", i + 1,
                              ShapeText(*v.arr)));
    }
    if (v.arr && v.arr->items.empty()) continue;
    Type t = v.arr ? ElementOf(v.type) : v.type;
    if (element == Type::Any) element = t;
    if (t != element) {
      return Fail(fmt::format("array items must all have one type: item {} is {}, the items before it {}", i + 1,
                              TypeName(t), TypeName(element)));
    }
    if (v.arr) {
      out.insert(out.end(), v.arr->items.begin(), v.arr->items.end());
    } else {
      out.push_back(v);
    }
  }
  return Ok(Value::MakeArray(element == Type::Any ? Type::Float : element, std::max<uint32_t>(rows, 1), std::move(out)));
}

EvalResult IndexValue(const Value& a, const Value* idx, size_t n) {
  if (!a.arr) {
    return Fail(fmt::format("only arrays can be indexed, not {}", TypeName(a.type)));
  }
  const Array& arr = *a.arr;
  std::string error;
  if (n == 2) {
    size_t r = 0, c = 0;
    if (!ToIndex(idx[0], arr.rows, r, error) || !ToIndex(idx[1], arr.columns, c, error)) {
      return Fail("row or column: " + error);
    }
    return Ok(arr.items[r * arr.columns + c]);
  }
  if (idx[0].arr) {
    // An index array picks items; a bool array of the same size masks them.
    const Array& pick = *idx[0].arr;
    std::vector<Value> out;
    if (idx[0].type == Type::BoolArray) {
      if (pick.items.size() != arr.items.size()) {
        return Fail(fmt::format("a bool mask must have as many items as the array ({} and {})", pick.items.size(),
                                arr.items.size()));
      }
      for (size_t i = 0; i < arr.items.size(); ++i) {
        if (pick.items[i].truthy()) out.push_back(arr.items[i]);
      }
    } else {
      for (const Value& p : pick.items) {
        size_t i = 0;
        if (!ToIndex(p, arr.items.size(), i, error)) return Fail(error);
        out.push_back(arr.items[i]);
      }
    }
    return Ok(Value::MakeArray(ElementOf(a.type), 1, std::move(out)));
  }
  size_t i = 0;
  if (!ToIndex(idx[0], arr.items.size(), i, error)) {
    return Fail(error);
  }
  return Ok(arr.items[i]);
}

EvalResult ApplyOperator(ExprOp op, const Value* a, size_t n) {
  if (a[0].arr || (n == 2 && a[1].arr)) {
    return ArrayOperator(op, a, n);
  }
  if (n == 1) {
    if (op == ExprOp::Neg) {
      if (!Numeric(a[0])) {
        return Fail(fmt::format("operator `-` needs a number, not {}", TypeName(a[0].type)));
      }
      return Ok(Value::Float(-a[0].num));
    }
    return Ok(Value::Bool(!a[0].truthy()));
  }
  const Value& l = a[0];
  const Value& r = a[1];
  bool text = l.type == Type::String || r.type == Type::String;
  if (text && op != ExprOp::Add && op != ExprOp::Eq && op != ExprOp::Ne && op != ExprOp::And && op != ExprOp::Or) {
    return Fail(fmt::format("this operator needs numbers, not {} and {}", TypeName(l.type), TypeName(r.type)));
  }
  switch (op) {
    case ExprOp::Add:
      if (l.type == Type::String || r.type == Type::String) {
        return Ok(Value::String(l.ToString() + r.ToString()));
      }
      return Ok(Value::Float(l.num + r.num));
    case ExprOp::Sub:
      return Ok(Value::Float(l.num - r.num));
    case ExprOp::Mul:
      return Ok(Value::Float(l.num * r.num));
    case ExprOp::Div:
      if (r.num == 0) {
        return Fail("division by zero");
      }
      return Ok(Value::Float(l.num / r.num));
    case ExprOp::Mod:
      if (r.num == 0) {
        return Fail("division by zero");
      }
      return Ok(Value::Float(std::fmod(l.num, r.num)));
    case ExprOp::Lt:
      return Ok(Value::Bool(l.num < r.num));
    case ExprOp::Le:
      return Ok(Value::Bool(l.num <= r.num));
    case ExprOp::Gt:
      return Ok(Value::Bool(l.num > r.num));
    case ExprOp::Ge:
      return Ok(Value::Bool(l.num >= r.num));
    case ExprOp::Eq:
    case ExprOp::Ne: {
      bool eq = (l.type == Type::String || r.type == Type::String) ? l.ToString() == r.ToString() : l.num == r.num;
      return Ok(Value::Bool(op == ExprOp::Eq ? eq : !eq));
    }
    case ExprOp::And:
      return Ok(Value::Bool(l.truthy() && r.truthy()));
    case ExprOp::Or:
      return Ok(Value::Bool(l.truthy() || r.truthy()));
    default:
      return Fail("not an operator");
  }
}

bool NeedsShape(BuiltinKind b) { return b >= BuiltinKind::PrintValue && b <= BuiltinKind::MinimumDistance; }

bool IsPure(BuiltinKind b) {
  return b != BuiltinKind::Rand && b != BuiltinKind::Prob && b != BuiltinKind::ListRandom && !NeedsShape(b);
}

EvalResult ApplyBuiltin(BuiltinKind b, const Value* a, size_t n) {
  const BuiltinInfo& info = InfoOf(b);
  for (size_t i = 0; i < n; ++i) {
    char k = ArgKindAt(info.args, i);
    if (k == 'n' && !Numeric(a[i])) {
      return Fail(fmt::format("argument {} of `{}` must be a number, not {}", i + 1, info.name, TypeName(a[i].type)));
    }
    if (k == 'a' && !a[i].arr) {
      return Fail(fmt::format("argument {} of `{}` must be an array, not {}", i + 1, info.name, TypeName(a[i].type)));
    }
  }
  if ((b == BuiltinKind::ToFloat || b == BuiltinKind::ToBool || b == BuiltinKind::Len) && a[0].arr) {
    return Fail(fmt::format("`{}` needs a single value, not {}; index the array first", info.name, TypeName(a[0].type)));
  }
  if (IsStringBuiltin(b)) return ApplyStringBuiltin(b, a, n);
  if (NeedsShape(b)) return Fail(fmt::format("`{}` needs a shape", info.name));
  auto x = [&](size_t i) { return i < n ? a[i].num : 0.0; };
  switch (b) {
    case BuiltinKind::IsNan:
      return Ok(Value::Bool(std::isnan(x(0))));
    case BuiltinKind::IsInf:
      return Ok(Value::Bool(std::isinf(x(0))));
    case BuiltinKind::Sum: {
      double total = 0;
      for (const Value& v : a[0].arr->items) total += v.num;
      return Ok(Value::Float(total));
    }
    case BuiltinKind::Min:
      return Ok(Value::Float(std::min(x(0), x(1))));
    case BuiltinKind::Max:
      return Ok(Value::Float(std::max(x(0), x(1))));
    case BuiltinKind::Floor:
      return Ok(Value::Float(std::floor(x(0))));
    case BuiltinKind::Ceil:
      return Ok(Value::Float(std::ceil(x(0))));
    case BuiltinKind::Round:
      return Ok(Value::Float(std::round(x(0))));
    case BuiltinKind::Rint:
      return Ok(Value::Float(std::nearbyint(x(0))));
    case BuiltinKind::Abs:
      return Ok(Value::Float(std::fabs(x(0))));
    case BuiltinKind::Sqrt:
      return Ok(Value::Float(std::sqrt(x(0))));
    case BuiltinKind::Pow:
      return Ok(Value::Float(std::pow(x(0), x(1))));
    case BuiltinKind::Exp:
      return Ok(Value::Float(std::exp(x(0))));
    case BuiltinKind::Ln:
      return Ok(Value::Float(std::log(x(0))));
    case BuiltinKind::Log10:
      return Ok(Value::Float(std::log10(x(0))));
    case BuiltinKind::Sin:
      return Ok(Value::Float(std::sin(x(0) * kDeg)));
    case BuiltinKind::Cos:
      return Ok(Value::Float(std::cos(x(0) * kDeg)));
    case BuiltinKind::Tan:
      return Ok(Value::Float(std::tan(x(0) * kDeg)));
    case BuiltinKind::Asin:
      return Ok(Value::Float(std::asin(x(0)) / kDeg));
    case BuiltinKind::Acos:
      return Ok(Value::Float(std::acos(x(0)) / kDeg));
    case BuiltinKind::Atan:
      return Ok(Value::Float(std::atan(x(0)) / kDeg));
    case BuiltinKind::Atan2:
      return Ok(Value::Float(std::atan2(x(0), x(1)) / kDeg));
    case BuiltinKind::Sign:
      return Ok(Value::Float(x(0) > 0 ? 1.0 : x(0) < 0 ? -1.0 : 0.0));
    case BuiltinKind::Clamp:
      return Ok(Value::Float(std::min(std::max(x(0), x(1)), x(2))));
    case BuiltinKind::Str:
      return Ok(Value::String(a[0].ToString()));

    case BuiltinKind::ToFloat:
      if (a[0].type == Type::String) {
        return Ok(Value::Float(std::strtod(a[0].text().c_str(), nullptr)));
      }
      return Ok(Value::Float(a[0].num));
    case BuiltinKind::ToBool:
      return Ok(Value::Bool(a[0].type == Type::String ? a[0].text() == "true" : a[0].truthy()));
    case BuiltinKind::Len:
      return Ok(Value::Float(static_cast<double>(a[0].text().size())));
    case BuiltinKind::Size:
      return Ok(Value::Float(static_cast<double>(a[0].arr->items.size())));
    case BuiltinKind::NRows:
      return Ok(Value::Float(a[0].arr->rows));
    case BuiltinKind::NColumns:
      return Ok(Value::Float(a[0].arr->columns));
    case BuiltinKind::Index: {
      const auto& items = a[0].arr->items;
      for (size_t i = 0; i < items.size(); ++i) {
        Value pair[2] = {items[i], a[1]};
        if (items[i].type == a[1].type && ApplyOperator(ExprOp::Eq, pair, 2).value.truthy()) {
          return Ok(Value::Float(static_cast<double>(i)));
        }
      }
      return Ok(Value::Float(-1));
    }
    case BuiltinKind::SortIndices: {
      const Array& arr = *a[0].arr;
      if (arr.rows > 1) {
        return Fail(fmt::format("`sortIndices` needs a one-row array, not {}", ShapeText(arr)));
      }
      std::vector<size_t> order(arr.items.size());
      std::iota(order.begin(), order.end(), size_t{0});
      std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) {
        const Value &p = arr.items[i], &q = arr.items[j];
        return p.type == Type::String ? p.text() < q.text() : p.num < q.num;
      });
      std::vector<Value> out;
      for (size_t i : order) out.push_back(Value::Float(static_cast<double>(i)));
      return Ok(Value::MakeArray(Type::Float, 1, std::move(out)));
    }
    case BuiltinKind::Transpose: {
      const Array& arr = *a[0].arr;
      std::vector<Value> out;
      out.reserve(arr.items.size());
      for (uint32_t c = 0; c < arr.columns; ++c) {
        for (uint32_t r = 0; r < arr.rows; ++r) out.push_back(arr.items[r * arr.columns + c]);
      }
      return Ok(Value::MakeArray(ElementOf(a[0].type), arr.columns, std::move(out)));
    }
    case BuiltinKind::FloatArray:
    case BuiltinKind::BoolArray:
    case BuiltinKind::StringArray: {
      Type to = ElementOf(info.result);
      if (n == 0) {
        return Ok(Value::MakeArray(to, 0, {}));
      }
      if (!a[0].arr) {
        return Ok(Value::MakeArray(to, 1, {ConvertItem(a[0], to)}));
      }
      std::vector<Value> out;
      for (const Value& v : a[0].arr->items) out.push_back(ConvertItem(v, to));
      return Ok(Value::MakeArray(to, a[0].arr->rows, std::move(out)));
    }
    case BuiltinKind::Rand:
    case BuiltinKind::Prob:
    case BuiltinKind::ListRandom:
      return Fail("random built-ins need a shape");
    default:
      break;
  }
  return Fail("unknown built-in");
}

bool ParseColor(const std::string& t, float rgb[3]) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  if (t.size() == 7 && t[0] == '#') {
    for (int i = 0; i < 3; ++i) {
      int hi = hex(t[1 + 2 * i]);
      int lo = hex(t[2 + 2 * i]);
      if (hi < 0 || lo < 0) {
        return false;
      }
      rgb[i] = static_cast<float>(hi * 16 + lo) / 255.0f;
    }
    return true;
  }
  if (t.size() == 4 && t[0] == '#') {
    for (int i = 0; i < 3; ++i) {
      int v = hex(t[1 + i]);
      if (v < 0) {
        return false;
      }
      rgb[i] = static_cast<float>(v * 17) / 255.0f;
    }
    return true;
  }
  return false;
}

}  // namespace sg::ir

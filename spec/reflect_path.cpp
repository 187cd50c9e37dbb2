#include "spec/reflect_path.h"

#include <algorithm>
#include <cctype>

#include "spec/spec_error.h"

namespace metachron::spec::detail {

namespace pb = google::protobuf;

std::vector<PathStep> split_path(const std::string& path) {
  std::vector<PathStep> steps;
  std::size_t pos = 0;
  while (true) {
    const std::size_t dot = path.find('.', pos);
    std::string part = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    PathStep step;
    if (const std::size_t br = part.find('['); br != std::string::npos) {
      const std::size_t close = part.find(']', br);
      const std::string digits =
          close == std::string::npos ? "" : part.substr(br + 1, close - br - 1);
      const bool ok = close == part.size() - 1 && !digits.empty() && digits.size() <= 6 &&
                      std::all_of(digits.begin(), digits.end(),
                                  [](unsigned char c) { return std::isdigit(c); });
      if (!ok) throw SpecError(path, "malformed index in '" + part + "' (expected name[N])");
      step.index = std::stoi(digits);
      part.resize(br);
    }
    if (part.empty()) throw SpecError(path, "empty field name in path");
    step.name = part;
    steps.push_back(std::move(step));
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return steps;
}

const pb::FieldDescriptor* find_field(const pb::Descriptor* type, const std::string& name) {
  if (const auto* f = type->FindFieldByName(name)) return f;
  for (int i = 0; i < type->field_count(); ++i)
    if (type->field(i)->json_name() == name) return type->field(i);
  return nullptr;
}

const pb::Descriptor* message_at(const pb::Descriptor* root, const std::string& path) {
  if (path.empty()) return root;
  const pb::Descriptor* type = root;
  std::vector<PathStep> steps;
  try {
    steps = split_path(path);
  } catch (const SpecError&) {
    return nullptr;
  }
  for (const auto& step : steps) {
    const auto* f = find_field(type, step.name);
    if (f == nullptr || f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) return nullptr;
    type = f->message_type();
  }
  return type;
}

std::string field_list(const pb::Descriptor* type) {
  std::string out;
  for (int i = 0; i < type->field_count(); ++i) {
    if (i) out += ", ";
    out += type->field(i)->name();
  }
  return out;
}

std::string enum_list(const pb::EnumDescriptor* type) {
  std::string out;
  for (int i = 0; i < type->value_count(); ++i) {
    const std::string& n = type->value(i)->name();
    if (n.ends_with("_UNSPECIFIED")) continue;
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

namespace {
// Levenshtein distance; names are short, so the O(n m) table is nothing.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Fields renamed for a unit in the name, or removed: the old name is refused (its proto name
// is reserved) with the new one or the reason, so an old spec fails with the fix rather than a
// guess.
struct RenamedField {
  const char* message;  // full proto name of the message holding it
  const char* old_name;
  const char* new_name;  // nullptr: removed
  const char* what;
};
constexpr RenamedField kRenamedFields[] = {
    {"metachron.v1.Solver", "temperature", "temperature_j", "the same k_B T, in joules"},
    {"metachron.v1.Solver", "mass_scale", nullptr,
     "inertial mass scaling failed its ensemble test (docs/solvers.md, \"Mass scaling\")"},
    {"metachron.v1.Solver", "implicit_order", nullptr,
     "the implicit solver is backward Euler; BDF2 bought nothing on the lift-off gait (docs/solvers.md, \"Removed: the potential merit and BDF2\")"},
};
}  // namespace

std::string unknown_field_hint(const pb::Descriptor* type, const std::string& name) {
  if (type == nullptr) return "";
  for (const RenamedField& r : kRenamedFields)
    if (type->full_name() == r.message && name == r.old_name)
      return r.new_name != nullptr ? std::string("; renamed '") + r.new_name + "' (" + r.what + ")"
                                   : std::string("; removed: ") + r.what;
  const pb::FieldDescriptor* best = nullptr;
  std::size_t best_d = 3;  // more than two edits away is not a typo
  for (int i = 0; i < type->field_count(); ++i) {
    const std::size_t d = edit_distance(name, type->field(i)->name());
    if (d < best_d) best_d = d, best = type->field(i);
  }
  if (best != nullptr) return "; did you mean '" + best->name() + "'?";
  return "; fields of " + type->name() + ": " + field_list(type);
}

}  // namespace metachron::spec::detail

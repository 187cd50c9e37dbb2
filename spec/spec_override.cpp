// `--set path=value` on protobuf field paths, by reflection: the override syntax follows the
// schema automatically, so new fields need no parser changes (docs/service.md: "a shell loop is
// a sweep").
#include <cerrno>
#include <cstdlib>
#include <limits>
#include <memory>

#include <google/protobuf/struct.pb.h>

#include "spec/reflect_path.h"
#include "spec/spec_io.h"

namespace metachron::spec {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

namespace {

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<std::string> split_list(const std::string& value) {
  std::vector<std::string> items;
  if (trim(value).empty()) return items;  // "path=" clears a list
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = value.find(',', pos);
    items.push_back(trim(value.substr(pos, comma == std::string::npos ? comma : comma - pos)));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return items;
}

// Converts text to one field's type; `bad` throws the path's error with the expected form.
class ValueParser {
 public:
  ValueParser(const std::string& path, const FD* field) : path_(path), field_(field) {}

  double to_double(const std::string& text) const {
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    // NaN and inf parse here on purpose: validation reports them with the allowed range.
    if (t.empty() || *end != '\0' || errno == ERANGE) bad(text, "a number");
    return v;
  }
  std::int64_t to_int(const std::string& text, std::int64_t lo, std::int64_t hi) const {
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
      bad(text, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::uint64_t to_uint(const std::string& text, std::uint64_t hi) const {
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(t.c_str(), &end, 10);
    if (t.empty() || t[0] == '-' || *end != '\0' || errno == ERANGE || v > hi)
      bad(text, "an integer in [0, " + std::to_string(hi) + "]");
    return v;
  }
  bool to_bool(const std::string& text) const {
    std::string t = trim(text);
    for (auto& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
    if (t == "false" || t == "0" || t == "no" || t == "off") return false;
    bad(text, "true or false");
  }
  const pb::EnumValueDescriptor* to_enum(const std::string& text) const {
    std::string t = trim(text);
    for (auto& c : t) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const auto* v = field_->enum_type()->FindValueByName(t);
    if (v == nullptr) bad(text, "one of " + detail::enum_list(field_->enum_type()));
    return v;
  }

  [[noreturn]] void bad(const std::string& text, const std::string& expected) const {
    throw SpecError(path_, "cannot parse '" + text + "', expected " + expected);
  }

 private:
  const std::string& path_;
  const FD* field_;
};

// Parses `text` as field f's type and sets it (singular f) or appends it (repeated f).
void put_scalar(pb::Message& msg, const FD* f, const std::string& text, const std::string& path) {
  const pb::Reflection* r = msg.GetReflection();
  const ValueParser p(path, f);
  const bool add = f->is_repeated();
  constexpr auto i32 = std::numeric_limits<std::int32_t>::max();
  constexpr auto u32 = std::numeric_limits<std::uint32_t>::max();
  switch (f->cpp_type()) {
    case FD::CPPTYPE_DOUBLE: {
      const double v = p.to_double(text);
      add ? r->AddDouble(&msg, f, v) : r->SetDouble(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_FLOAT: {
      const auto v = static_cast<float>(p.to_double(text));
      add ? r->AddFloat(&msg, f, v) : r->SetFloat(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_INT32: {
      const auto v = static_cast<std::int32_t>(p.to_int(text, -i32 - 1, i32));
      add ? r->AddInt32(&msg, f, v) : r->SetInt32(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_INT64: {
      const auto v = p.to_int(text, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
      add ? r->AddInt64(&msg, f, v) : r->SetInt64(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_UINT32: {
      const auto v = static_cast<std::uint32_t>(p.to_uint(text, u32));
      add ? r->AddUInt32(&msg, f, v) : r->SetUInt32(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_UINT64: {
      const auto v = p.to_uint(text, std::numeric_limits<std::uint64_t>::max());
      add ? r->AddUInt64(&msg, f, v) : r->SetUInt64(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_BOOL: {
      const bool v = p.to_bool(text);
      add ? r->AddBool(&msg, f, v) : r->SetBool(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_ENUM: {
      const pb::EnumValueDescriptor* v = p.to_enum(text);
      add ? r->AddEnum(&msg, f, v) : r->SetEnum(&msg, f, v);
      break;
    }
    case FD::CPPTYPE_STRING: add ? r->AddString(&msg, f, text) : r->SetString(&msg, f, text); break;
    case FD::CPPTYPE_MESSAGE: break;  // handled by the caller
  }
}

void set_repeated_scalar(pb::Message& msg, const FD* f, int i, const std::string& text,
                         const std::string& path) {
  // Parse through a scratch message (one parser for all types), then copy the one value.
  std::unique_ptr<pb::Message> scratch(msg.New());
  put_scalar(*scratch, f, text, path);
  const pb::Reflection* r = msg.GetReflection();
  const pb::Reflection* sr = scratch->GetReflection();
  switch (f->cpp_type()) {
    case FD::CPPTYPE_DOUBLE: r->SetRepeatedDouble(&msg, f, i, sr->GetRepeatedDouble(*scratch, f, 0)); break;
    case FD::CPPTYPE_FLOAT: r->SetRepeatedFloat(&msg, f, i, sr->GetRepeatedFloat(*scratch, f, 0)); break;
    case FD::CPPTYPE_INT32: r->SetRepeatedInt32(&msg, f, i, sr->GetRepeatedInt32(*scratch, f, 0)); break;
    case FD::CPPTYPE_INT64: r->SetRepeatedInt64(&msg, f, i, sr->GetRepeatedInt64(*scratch, f, 0)); break;
    case FD::CPPTYPE_UINT32: r->SetRepeatedUInt32(&msg, f, i, sr->GetRepeatedUInt32(*scratch, f, 0)); break;
    case FD::CPPTYPE_UINT64: r->SetRepeatedUInt64(&msg, f, i, sr->GetRepeatedUInt64(*scratch, f, 0)); break;
    case FD::CPPTYPE_BOOL: r->SetRepeatedBool(&msg, f, i, sr->GetRepeatedBool(*scratch, f, 0)); break;
    case FD::CPPTYPE_ENUM: r->SetRepeatedEnum(&msg, f, i, sr->GetRepeatedEnum(*scratch, f, 0)); break;
    case FD::CPPTYPE_STRING: r->SetRepeatedString(&msg, f, i, sr->GetRepeatedString(*scratch, f, 0)); break;
    case FD::CPPTYPE_MESSAGE: break;
  }
}

bool is_list_value(const FD* f) {
  return f->cpp_type() == FD::CPPTYPE_MESSAGE &&
         f->message_type() == pb::ListValue::descriptor();
}
bool is_vec3(const FD* f) {
  return f->cpp_type() == FD::CPPTYPE_MESSAGE &&
         f->message_type() == v1::Vec3::descriptor();
}

// ListValue (magnetization.per_cilium_deg): a comma list of numbers, or one item by index.
void set_list_value(pb::ListValue& list, const std::optional<int>& index, const std::string& value,
                    const std::string& path, const FD* f) {
  const ValueParser p(path, f);
  if (index) {
    if (*index > list.values_size())
      throw SpecError(path, "index " + std::to_string(*index) + " is past the end (the list has " +
                                std::to_string(list.values_size()) + " items)");
    const double v = p.to_double(value);
    (*index == list.values_size() ? list.add_values() : list.mutable_values(*index))
        ->set_number_value(v);
    return;
  }
  list.clear_values();
  for (const auto& item : split_list(value)) list.add_values()->set_number_value(p.to_double(item));
}

void set_vec3(v1::Vec3& v, const std::string& value, const std::string& path, const FD* f) {
  const auto items = split_list(value);
  const ValueParser p(path, f);
  if (items.size() != 3) p.bad(value, "x,y,z (three numbers) or a component (" + path + ".x=...)");
  v.set_x(p.to_double(items[0]));
  v.set_y(p.to_double(items[1]));
  v.set_z(p.to_double(items[2]));
}

}  // namespace

void apply_override(JobSpec& spec, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos)
    throw SpecError(assignment, "expected path=value (e.g. field.magnitude_t=0.04)");
  apply_override(spec, trim(assignment.substr(0, eq)), assignment.substr(eq + 1));
}

void apply_override(JobSpec& spec, const std::string& path, const std::string& value) {
  if (path.empty()) throw SpecError("", "empty field path in --set");
  const auto steps = detail::split_path(path);
  pb::Message* msg = &spec;
  std::string prefix;
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const auto& step = steps[s];
    const bool last = s + 1 == steps.size();
    const pb::Descriptor* type = msg->GetDescriptor();
    const FD* f = detail::find_field(type, step.name);
    const std::string here = prefix.empty() ? step.name : prefix + "." + step.name;
    if (f == nullptr)
      throw SpecError(here, "unknown field" + detail::unknown_field_hint(type, step.name));
    const pb::Reflection* r = msg->GetReflection();

    if (is_list_value(f) && last) {
      set_list_value(*static_cast<pb::ListValue*>(r->MutableMessage(msg, f)), step.index, value,
                     path, f);
      return;
    }
    if (step.index && !f->is_repeated())
      throw SpecError(here, "is not a list; drop the [" + std::to_string(*step.index) + "]");

    if (!last) {
      if (f->cpp_type() != FD::CPPTYPE_MESSAGE)
        throw SpecError(here, "is a value, not a message; nothing is below it");
      if (f->is_repeated()) {
        if (!step.index)
          throw SpecError(here, "is a list of messages; address an item as " + here + "[N]");
        const int size = r->FieldSize(*msg, f);
        if (*step.index > size)
          throw SpecError(here, "index " + std::to_string(*step.index) +
                                    " is past the end (the list has " + std::to_string(size) +
                                    " items; index " + std::to_string(size) + " appends)");
        msg = *step.index == size ? r->AddMessage(msg, f) : r->MutableRepeatedMessage(msg, f, *step.index);
      } else {
        msg = r->MutableMessage(msg, f);  // creates it; clears the other members of a oneof
      }
      prefix = here;
      // (Appended piecewise: GCC 12 warns falsely on "literal" + std::string here, PR 105329.)
      if (step.index) prefix.append("[").append(std::to_string(*step.index)).append("]");
      continue;
    }

    // The last step: the value itself.
    if (f->cpp_type() == FD::CPPTYPE_MESSAGE) {
      if (is_vec3(f) && !f->is_repeated()) {
        set_vec3(*static_cast<v1::Vec3*>(r->MutableMessage(msg, f)), value, path, f);
        return;
      }
      throw SpecError(here, "is a message; set one of its fields (" +
                                detail::field_list(f->message_type()) + ")");
    }
    if (f->is_repeated()) {
      if (step.index) {
        const int size = r->FieldSize(*msg, f);
        if (*step.index > size)
          throw SpecError(here, "index " + std::to_string(*step.index) + " is past the end");
        if (*step.index == size) {
          put_scalar(*msg, f, value, path);
        } else {
          set_repeated_scalar(*msg, f, *step.index, value, path);
        }
        return;
      }
      // Parse into a scratch message first so that a bad item leaves the spec unchanged.
      std::unique_ptr<pb::Message> scratch(msg->New());
      const auto items = split_list(value);
      for (const auto& item : items) put_scalar(*scratch, f, item, path);
      r->ClearField(msg, f);
      for (const auto& item : items) put_scalar(*msg, f, item, path);
      return;
    }
    put_scalar(*msg, f, value, path);
    return;
  }
}

}  // namespace metachron::spec

// The schema-wide checks, by reflection so that new fields are covered without code: every
// number finite, every enum value a known one, every per-cilium list item a number.
#include <cmath>

#include <google/protobuf/struct.pb.h>

#include "spec/checks.h"
#include "spec/reflect_path.h"
#include "spec/validate.h"

namespace metachron::spec::detail {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

namespace {

void check_double(double v, const std::string& path, std::vector<FieldError>& out) {
  if (std::isnan(v)) out.push_back({path, "NaN is not allowed (a finite number is required)"});
  else if (std::isinf(v)) out.push_back({path, format_number(v) + " is not allowed (a finite number is required)"});
}

void check_list_value(const pb::ListValue& list, const std::string& path,
                      std::vector<FieldError>& out) {
  for (int i = 0; i < list.values_size(); ++i) {
    const std::string item = path + "[" + std::to_string(i) + "]";
    const pb::Value& v = list.values(i);
    if (v.kind_case() != pb::Value::kNumberValue)
      out.push_back({item, "must be a number"});
    else
      check_double(v.number_value(), item, out);
  }
}

void walk(const pb::Message& msg, const std::string& prefix, std::vector<FieldError>& out) {
  const pb::Reflection* r = msg.GetReflection();
  std::vector<const FD*> fields;
  r->ListFields(msg, &fields);  // set fields only, in field-number order
  for (const FD* f : fields) {
    const std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
    const int n = f->is_repeated() ? r->FieldSize(msg, f) : 1;
    for (int i = 0; i < n; ++i) {
      const std::string p = f->is_repeated() ? path + "[" + std::to_string(i) + "]" : path;
      switch (f->cpp_type()) {
        case FD::CPPTYPE_DOUBLE:
          check_double(f->is_repeated() ? r->GetRepeatedDouble(msg, f, i) : r->GetDouble(msg, f), p, out);
          break;
        case FD::CPPTYPE_FLOAT:
          check_double(f->is_repeated() ? r->GetRepeatedFloat(msg, f, i) : r->GetFloat(msg, f), p, out);
          break;
        case FD::CPPTYPE_ENUM: {
          const int v = f->is_repeated() ? r->GetRepeatedEnumValue(msg, f, i) : r->GetEnumValue(msg, f);
          if (f->enum_type()->FindValueByNumber(v) == nullptr)
            out.push_back({p, "unknown value " + std::to_string(v) + "; allowed " +
                                  enum_list(f->enum_type())});
          break;
        }
        case FD::CPPTYPE_MESSAGE: {
          const pb::Message& sub =
              f->is_repeated() ? r->GetRepeatedMessage(msg, f, i) : r->GetMessage(msg, f);
          if (f->message_type() == pb::ListValue::descriptor())
            check_list_value(static_cast<const pb::ListValue&>(sub), p, out);
          else
            walk(sub, p, out);
          break;
        }
        default:
          break;
      }
    }
  }
}

}  // namespace

void validate_numbers(const v1::JobSpec& spec, std::vector<FieldError>& out) { walk(spec, "", out); }

}  // namespace metachron::spec::detail

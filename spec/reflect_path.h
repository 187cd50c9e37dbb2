#pragma once
// Internal: dotted protobuf field paths ("constraints.locks[1].nodes.max_m.y") over message
// descriptors, shared by --set overrides and the JSON error messages.
#include <optional>
#include <string>
#include <vector>

#include <google/protobuf/descriptor.h>

namespace metachron::spec::detail {

struct PathStep {
  std::string name;
  std::optional<int> index;  // "name[3]"
};

// Splits "a.b[2].c"; throws SpecError(path, ...) on an empty or malformed step.
std::vector<PathStep> split_path(const std::string& path);

// By proto name, then by JSON (lowerCamel) name; nullptr when absent.
const google::protobuf::FieldDescriptor* find_field(const google::protobuf::Descriptor* type,
                                                    const std::string& name);

// The descriptor reached by following `path` (message-typed steps only), nullptr if a step is
// not a message field. Indexes are ignored.
const google::protobuf::Descriptor* message_at(const google::protobuf::Descriptor* root,
                                               const std::string& path);

// "a, b, c": the fields of a message, for "allowed" lists.
std::string field_list(const google::protobuf::Descriptor* type);
// "A, B": an enum's value names without the *_UNSPECIFIED placeholder.
std::string enum_list(const google::protobuf::EnumDescriptor* type);

// "; did you mean 'x'?" when a field of `type` is within a small edit distance of `name`,
// otherwise "; fields of <Type>: a, b, c".
std::string unknown_field_hint(const google::protobuf::Descriptor* type, const std::string& name);

}  // namespace metachron::spec::detail

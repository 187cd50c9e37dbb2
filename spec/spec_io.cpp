#include "spec/spec_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>

#include "spec/reflect_path.h"

namespace metachron::spec {

namespace pb = google::protobuf;

namespace {

std::string first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
  return line;
}

// protobuf 3.21's JSON parser reports "(a.b) name: Cannot find field." or
// "(a.b.c): invalid value X for type T"; turn that into a FieldError with a readable reason.
FieldError json_error(const std::string& raw) {
  const std::string msg = first_line(raw);
  const pb::Descriptor* root = JobSpec::descriptor();
  std::string where, rest = msg;
  if (msg.starts_with("(")) {
    if (const std::size_t close = msg.find(')'); close != std::string::npos) {
      where = msg.substr(1, close - 1);
      rest = msg.substr(close + 1);
      if (rest.starts_with(":")) rest.erase(0, 1);
      if (rest.starts_with(" ")) rest.erase(0, 1);
    }
  }
  if (const std::size_t p = rest.find(": Cannot find field."); p != std::string::npos) {
    const std::string name = rest.substr(0, p);
    std::string path = where.empty() ? name : where + "." + name;
    // Hints need the parent's descriptor; list indexes don't change it.
    std::string parent = where;
    for (std::size_t b; (b = parent.find('[')) != std::string::npos;)
      parent.erase(b, parent.find(']', b) - b + 1);
    return {path, "unknown field" +
                      detail::unknown_field_hint(detail::message_at(root, parent), name)};
  }
  if (rest.starts_with("invalid value oneof field")) {
    const pb::Descriptor* type = detail::message_at(root, where);
    std::string which;
    if (type != nullptr && type->real_oneof_decl_count() > 0) {
      const pb::OneofDescriptor* o = type->oneof_decl(0);
      for (int i = 0; i < o->field_count(); ++i) {
        if (i) which += ", ";
        which += o->field(i)->name();
      }
    }
    return {where, "only one of " + (which.empty() ? std::string("the oneof") : which) +
                       " may be set"};
  }
  if (rest.starts_with("invalid value ") && !where.empty()) {
    std::string value = rest.substr(14, rest.find(" for type ") - 14);
    std::string expected;
    const std::size_t dot = where.rfind('.');
    std::string parent = dot == std::string::npos ? "" : where.substr(0, dot);
    std::string name = dot == std::string::npos ? where : where.substr(dot + 1);
    for (std::size_t b; (b = parent.find('[')) != std::string::npos;)
      parent.erase(b, parent.find(']', b) - b + 1);
    if (const std::size_t b = name.find('['); b != std::string::npos) name.resize(b);
    if (const pb::Descriptor* t = detail::message_at(root, parent)) {
      if (const auto* f = detail::find_field(t, name)) {
        using FD = pb::FieldDescriptor;
        switch (f->cpp_type()) {
          case FD::CPPTYPE_ENUM: expected = "one of " + detail::enum_list(f->enum_type()); break;
          case FD::CPPTYPE_UINT32:
          case FD::CPPTYPE_UINT64: expected = "a non-negative integer"; break;
          case FD::CPPTYPE_INT32:
          case FD::CPPTYPE_INT64: expected = "an integer"; break;
          case FD::CPPTYPE_DOUBLE:
          case FD::CPPTYPE_FLOAT: expected = "a number"; break;
          case FD::CPPTYPE_BOOL: expected = "true or false"; break;
          case FD::CPPTYPE_STRING:
            expected = f->type() == FD::TYPE_BYTES ? "base64 bytes" : "a string";
            break;
          case FD::CPPTYPE_MESSAGE:
            expected = f->message_type()->full_name() == "google.protobuf.ListValue"
                           ? "a list"
                           : "an object with fields " + detail::field_list(f->message_type());
            break;
        }
      }
    }
    return {where, "invalid value " + value + (expected.empty() ? "" : ", expected " + expected)};
  }
  if (rest.starts_with(": ")) rest.erase(0, 2);
  if (rest.starts_with("Root element must be a message"))
    return {"", "invalid JSON: the top level must be an object (a metachron.v1.JobSpec)"};
  return {where, where.empty() ? "invalid JSON: " + rest : rest};
}

// -0.0 and 0.0 are one number, but protobuf's binary form keeps a proto3 -0.0 (its bits are
// not zero) while the JSON printer drops it as a default, so a spec read back from the JSON
// written for it would get another fingerprint (found by fuzz/fuzz_jobspec). Zeros are made
// +0.0 throughout; a plain proto3 field set to +0.0 is then simply unset, as in the JSON.
void positive_zeros(pb::Message& m) {
  const pb::Reflection* r = m.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const pb::FieldDescriptor* f : fields) {
    const int n = f->is_repeated() ? r->FieldSize(m, f) : 1;
    for (int i = 0; i < n; ++i) {
      switch (f->cpp_type()) {
        case pb::FieldDescriptor::CPPTYPE_DOUBLE:
          if (f->is_repeated() ? r->GetRepeatedDouble(m, f, i) == 0 : r->GetDouble(m, f) == 0)
            f->is_repeated() ? r->SetRepeatedDouble(&m, f, i, 0.0) : r->SetDouble(&m, f, 0.0);
          break;
        case pb::FieldDescriptor::CPPTYPE_FLOAT:
          if (f->is_repeated() ? r->GetRepeatedFloat(m, f, i) == 0 : r->GetFloat(m, f) == 0)
            f->is_repeated() ? r->SetRepeatedFloat(&m, f, i, 0.0f) : r->SetFloat(&m, f, 0.0f);
          break;
        case pb::FieldDescriptor::CPPTYPE_MESSAGE:
          positive_zeros(f->is_repeated() ? *r->MutableRepeatedMessage(&m, f, i) : *r->MutableMessage(&m, f));
          break;
        default:
          break;
      }
    }
  }
}

}  // namespace

JobSpec parse_spec_json(const std::string& json) {
  JobSpec spec;
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // a typo must be an error, not a silent default
  const auto status = pb::util::JsonStringToMessage(json, &spec, options);
  if (!status.ok()) throw SpecError({json_error(std::string(status.message()))});
  positive_zeros(spec);
  return spec;
}

JobSpec load_spec_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SpecError("", "cannot read spec file '" + path + "': is a directory");
  // 64 MiB of inline mesh content is ~86 MiB of base64; anything far beyond is not a spec.
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > (std::uintmax_t{128} << 20))
    throw SpecError("", "spec file '" + path + "' is " + std::to_string(size) +
                            " bytes, more than 128 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError("", "cannot read spec file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_spec_json(text.str());
  } catch (const SpecError& e) {
    // Name the file in whole-file problems (syntax errors); field errors already say where.
    std::vector<FieldError> errors = e.errors();
    for (auto& fe : errors)
      if (fe.path.empty()) fe.message = path + ": " + fe.message;
    throw SpecError(std::move(errors));
  }
}

std::string spec_base_dir(const std::string& spec_path) {
  const std::filesystem::path dir = std::filesystem::path(spec_path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

std::string to_json(const JobSpec& spec) {
  std::string out;
  pb::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;  // the contract's paths are snake_case
  const auto status = pb::util::MessageToJsonString(spec, &out, options);
  if (!status.ok()) throw std::runtime_error("cannot print spec: " + std::string(status.message()));
  return out;
}

// Through a temporary file and a rename: a run directory's spec.json is what a resume reads, so
// a write cut short must leave the old one, not half of the new one.
void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write '" + path + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write '" + path + "': " + ec.message());
}

void save_spec_file(const JobSpec& spec, const std::string& path) { write_file_atomically(path, to_json(spec)); }

std::string fingerprint(const JobSpec& spec) {
  JobSpec s = spec;
  s.mutable_solver()->clear_threads();
  positive_zeros(s);
  // Deterministic: map entries (google.protobuf.Struct values) in key order.
  std::string out;
  {
    pb::io::StringOutputStream stream(&out);
    pb::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    s.SerializeToCodedStream(&coded);
  }
  return out;
}

Continuation continuation(const JobSpec& spec, const std::string& print) {
  if (fingerprint(spec) == print) return Continuation::kSame;
  // A fingerprint is the spec's own bytes (above), so the checkpoint's spec can be read back.
  JobSpec taken;
  if (!taken.ParseFromString(print)) return Continuation::kNone;
  JobSpec longer = spec;
  longer.mutable_solver()->set_duration_s(taken.solver().duration_s());
  return fingerprint(longer) == print ? Continuation::kOtherDuration : Continuation::kNone;
}

}  // namespace metachron::spec

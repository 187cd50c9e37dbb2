#include "spec/prepare.h"

#include "core/model/compile.h"

namespace metachron::spec {

Prepared prepare(const v1::JobSpec& spec, const TranslateOptions& options) {
  Prepared p{to_scene(spec, options), {}};
  p.model = compile(p.scene);
  return p;
}

TranslateOptions confined_to(const std::string& allowed_dir) {
  TranslateOptions o;
  o.base_dir = allowed_dir;
  o.allowed_root = allowed_dir;
  return o;
}

}  // namespace metachron::spec

#include "registry.h"

namespace rvbench::studies {

const std::vector<MethodRegistration>& method_registry() {
#define RVBENCH_REGISTER_METHOD(name) name##_method(),
  static const std::vector<MethodRegistration> all = {
      RVBENCH_BUILTIN_METHODS(RVBENCH_REGISTER_METHOD)};
#undef RVBENCH_REGISTER_METHOD
  return all;
}

}  // namespace rvbench::studies

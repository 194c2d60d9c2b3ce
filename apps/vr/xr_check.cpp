#include "xr_check.h"

#include <openxr/openxr_reflection.h>

#include <atomic>

namespace semcage::vr {
namespace {

std::atomic<XrInstance> g_instance{XR_NULL_HANDLE};

const char* header_name(XrResult r) {
  switch (r) {
#define SEMCAGE_XR_RESULT_CASE(name, value) \
  case name:                                \
    return #name;
    XR_LIST_ENUM_XrResult(SEMCAGE_XR_RESULT_CASE)
#undef SEMCAGE_XR_RESULT_CASE
        default : return nullptr;
  }
}

}  // namespace

void set_result_instance(XrInstance instance) { g_instance = instance; }

std::string result_name(XrResult r) {
  const XrInstance instance = g_instance;
  if (instance != XR_NULL_HANDLE) {
    char buffer[XR_MAX_RESULT_STRING_SIZE] = {};
    if (XR_SUCCEEDED(xrResultToString(instance, r, buffer)) && buffer[0] != '\0') return buffer;
  }
  if (const char* name = header_name(r)) return name;
  return "XrResult(" + std::to_string(static_cast<int>(r)) + ")";
}

void throw_xr_error(XrResult r, const char* call, const char* file, int line) {
  throw XrError(std::string(call) + " failed with " + result_name(r) + " at " + file + ":" + std::to_string(line), r,
                call);
}

}  // namespace semcage::vr

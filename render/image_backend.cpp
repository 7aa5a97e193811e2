#include "render/image_backend.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <mutex>

#include "core/error.h"

namespace photic {

namespace {

// The directory of the running executable ("" if unknown).
std::string executableDir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  const std::string exe(buf, size_t(n));
  const size_t slash = exe.rfind('/');
  return slash == std::string::npos ? "" : exe.substr(0, slash);
}

const ImageBackend* load(std::string& tried) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("PHOTIC_IMAGE_MODULE"); env && *env) {
    candidates.emplace_back(env);  // named: that one only
  } else {
    if (const std::string dir = executableDir(); !dir.empty()) candidates.push_back(dir + "/libphotic_oiio.so");
    candidates.emplace_back(PHOTIC_IMAGE_MODULE_PATH);
  }
  for (const std::string& path : candidates) {
    if (::access(path.c_str(), F_OK) != 0) {
      tried += (tried.empty() ? "" : "; ") + path + ": not found";
      continue;
    }
    // Local: OpenImageIO's hundreds of libraries stay out of the program's symbol scope.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      tried += (tried.empty() ? "" : "; ") + std::string(why ? why : path + ": cannot open");
      continue;
    }
    const auto entry = reinterpret_cast<ImageBackendEntry>(::dlsym(handle, "photic_image_backend"));
    const ImageBackend* backend = entry ? entry() : nullptr;
    if (!backend || backend->version != kImageBackendVersion) {
      tried += (tried.empty() ? "" : "; ") + path + ": not this build's image module";
      ::dlclose(handle);
      continue;
    }
    return backend;  // kept open for the process's lifetime
  }
  return nullptr;
}

}  // namespace

const ImageBackend& imageBackend() {
  static std::once_flag once;
  static const ImageBackend* backend = nullptr;
  static std::string tried;
  std::call_once(once, [] { backend = load(tried); });
  if (!backend) throw Error("cannot load photic's image module (OpenImageIO): " + tried);
  return *backend;
}

}  // namespace photic

// NVRTC through dlopen (see nvrtc_compiler.hpp).
#include "src/runtime/nvrtc_compiler.hpp"

#include <dlfcn.h>
#include <nvrtc.h>

#include <cstdlib>
#include <mutex>

#include "src/util/errors.hpp"

#ifndef ODEATLAS_NVRTC_LIBRARY
#define ODEATLAS_NVRTC_LIBRARY "libnvrtc.so"
#endif

namespace odeatlas {

namespace {

/// The functions odeatlas calls, from the library.
struct Nvrtc {
  decltype(&nvrtcVersion) version = nullptr;
  decltype(&nvrtcCreateProgram) create = nullptr;
  decltype(&nvrtcDestroyProgram) destroy = nullptr;
  decltype(&nvrtcAddNameExpression) add_name = nullptr;
  decltype(&nvrtcCompileProgram) compile = nullptr;
  decltype(&nvrtcGetProgramLogSize) log_size = nullptr;
  decltype(&nvrtcGetProgramLog) log = nullptr;
  decltype(&nvrtcGetCUBINSize) cubin_size = nullptr;
  decltype(&nvrtcGetCUBIN) cubin = nullptr;
  decltype(&nvrtcGetLoweredName) lowered = nullptr;
  decltype(&nvrtcGetErrorString) error = nullptr;
};

const Nvrtc& nvrtc() {
  static Nvrtc n;
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    const char* env = std::getenv("ODEATLAS_NVRTC");
    std::vector<std::string> tried;
    void* h = nullptr;
    for (const std::string& name : env && *env ? std::vector<std::string>{env}
                                               : std::vector<std::string>{ODEATLAS_NVRTC_LIBRARY, "libnvrtc.so"}) {
      tried.push_back(name);
      if ((h = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL))) break;
    }
    if (!h) {
      std::string list;
      for (const std::string& t : tried) list += (list.empty() ? "" : ", ") + t;
      failure = "CUDA kernels of a model compiled at run time need NVRTC (CUDA's run-time compiler): cannot load " + list +
                " (" + dlerror() + "); install the CUDA toolkit's libnvrtc or set ODEATLAS_NVRTC to its path";
      return;
    }
    auto get = [&](auto& f, const char* symbol) { f = reinterpret_cast<std::remove_reference_t<decltype(f)>>(dlsym(h, symbol)); };
    get(n.version, "nvrtcVersion");
    get(n.create, "nvrtcCreateProgram");
    get(n.destroy, "nvrtcDestroyProgram");
    get(n.add_name, "nvrtcAddNameExpression");
    get(n.compile, "nvrtcCompileProgram");
    get(n.log_size, "nvrtcGetProgramLogSize");
    get(n.log, "nvrtcGetProgramLog");
    get(n.cubin_size, "nvrtcGetCUBINSize");
    get(n.cubin, "nvrtcGetCUBIN");
    get(n.lowered, "nvrtcGetLoweredName");
    get(n.error, "nvrtcGetErrorString");
    if (!n.version || !n.create || !n.destroy || !n.add_name || !n.compile || !n.log_size || !n.log || !n.cubin_size ||
        !n.cubin || !n.lowered || !n.error)
      failure = tried.back() + " is not a usable NVRTC (a function is missing)";
  });
  if (!failure.empty()) throw InputError(failure);
  return n;
}

}  // namespace

std::string nvrtc_version() {
  int major = 0, minor = 0;
  nvrtc().version(&major, &minor);
  return std::to_string(major) + "." + std::to_string(minor);
}

NvrtcOutput nvrtc_compile(const std::string& unit, const std::string& unit_name,
                          const std::vector<std::pair<std::string, std::string>>& headers, int arch,
                          const std::vector<std::string>& expressions, const std::vector<std::string>& options) {
  const Nvrtc& n = nvrtc();
  std::vector<const char*> header_texts, header_names;
  for (const auto& [name, text] : headers) {
    header_names.push_back(name.c_str());
    header_texts.push_back(text.c_str());
  }
  nvrtcProgram program = nullptr;
  if (n.create(&program, unit.c_str(), unit_name.c_str(), static_cast<int>(headers.size()), header_texts.data(),
               header_names.data()) != NVRTC_SUCCESS)
    throw InputError(unit_name + ": NVRTC cannot create the program");
  struct Destroy {
    const Nvrtc& n;
    nvrtcProgram& p;
    ~Destroy() { n.destroy(&p); }
  } destroy{n, program};
  for (const std::string& e : expressions) n.add_name(program, e.c_str());
  std::vector<std::string> all{"--gpu-architecture=sm_" + std::to_string(arch)};
  all.insert(all.end(), options.begin(), options.end());
  std::vector<const char*> option_texts;
  for (const std::string& o : all) option_texts.push_back(o.c_str());
  const nvrtcResult compiled = n.compile(program, static_cast<int>(option_texts.size()), option_texts.data());
  NvrtcOutput out;
  std::size_t size = 0;
  n.log_size(program, &size);
  out.log.assign(size, '\0');
  n.log(program, out.log.data());
  while (!out.log.empty() && (out.log.back() == '\0' || out.log.back() == '\n')) out.log.pop_back();
  if (compiled != NVRTC_SUCCESS)
    throw InputError(unit_name + ": the CUDA kernels do not compile (NVRTC " + nvrtc_version() + ", sm_" + std::to_string(arch) +
                     ", " + n.error(compiled) + "):\n" + out.log.substr(0, 4000));
  n.cubin_size(program, &size);
  out.cubin.assign(size, '\0');
  n.cubin(program, out.cubin.data());
  for (const std::string& e : expressions) {
    const char* lowered = nullptr;
    if (n.lowered(program, e.c_str(), &lowered) != NVRTC_SUCCESS || !lowered)
      throw InputError(unit_name + ": NVRTC has no kernel " + e);
    out.lowered.emplace_back(lowered);
  }
  return out;
}

}  // namespace odeatlas

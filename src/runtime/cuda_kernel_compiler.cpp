// Compiling a run-time model's CUDA kernels (see cuda_kernel_compiler.hpp).
#include "src/runtime/cuda_kernel_compiler.hpp"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "kernels/methods/all_methods.hpp"
#include "src/backends/cuda_block.hpp"
#include "src/runtime/cuda_kernel_source.hpp"
#include "src/runtime/nvrtc_compiler.hpp"
#include "src/runtime/object_cache.hpp"
#include "src/runtime/toolchain.hpp"
#include "src/util/errors.hpp"
#include "src/util/hash.hpp"
#include "src/util/source_hashes.hpp"

namespace odeatlas {

namespace {

/// NVRTC's options: the language and flags the built-in kernels are compiled with (nvcc's
/// -lineinfo, the occupancy budget; -default-device for what nvcc's --expt-relaxed-constexpr
/// allows: NVRTC compiles no host code, so unannotated functions are device functions), ptxas's
/// report, and the headers:
/// odeatlas's, its standard-library shims over CUDA's libcu++ (src/runtime/nvrtc_std), libcu++.
std::vector<std::string> options(const Toolchain& t) {
  return {"-std=c++17",
          "-lineinfo",
          "-default-device",
          "--ptxas-options=-v",
          "-DODEATLAS_CUDA_MIN_BLOCKS=" + std::to_string(occupancy_min_blocks),
          "-DODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL=" + std::to_string(variational_occupancy_min_blocks),
          "-I" + t.include_dir + "/src/runtime/nvrtc_std",
          "-I" + t.cuda_include_dir + "/cccl",
          "-I" + t.cuda_include_dir,
          "-I" + t.include_dir};
}

/// The cached object: "odeatlas-cubin-v1", the number of kernels, their lowered names, a line
/// each, the length of NVRTC's log and the log, then the cubin's bytes.
void write_object(const std::string& path, const NvrtcOutput& o) {
  std::ofstream out(path, std::ios::binary);
  out << "odeatlas-cubin-v1\n" << o.lowered.size() << "\n";
  for (const std::string& l : o.lowered) out << l << "\n";
  out << o.log.size() << "\n" << o.log;
  out.write(o.cubin.data(), static_cast<std::streamsize>(o.cubin.size()));
  if (!out) throw InputError("cannot write the compiled CUDA kernels to " + path);
}

void read_object(const std::string& path, CudaKernelObject& k) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  std::size_t n = 0;
  std::getline(in, magic);
  in >> n;
  in.ignore(1);
  if (magic != "odeatlas-cubin-v1" || !in) throw InputError(path + ": not a cached odeatlas CUDA object (remove it)");
  k.lowered.resize(n);
  for (std::string& l : k.lowered) std::getline(in, l);
  std::size_t log = 0;
  in >> log;
  in.ignore(1);
  k.log.assign(log, '\0');
  in.read(k.log.data(), static_cast<std::streamsize>(log));
  if (!in) throw InputError(path + ": a damaged cached odeatlas CUDA object (remove it)");
  std::ostringstream rest;
  rest << in.rdbuf();
  k.cubin = rest.str();
}

}  // namespace

CudaKernelObject cuda_kernels(const ModelSource& source, const std::string& model_key, int arch,
                              const std::vector<std::string>& expressions) {
  const Toolchain t = runtime_toolchain();
  if (t.cuda_include_dir.empty())
    throw InputError("CUDA kernels of a model compiled at run time need CUDA's headers: set ODEATLAS_CUDA_INCLUDE_DIR to the "
                     "toolkit's include folder");
  const std::vector<std::string> opts = options(t);
  // The kernels' own sources are in the key (a cache shared by builds must not hand one build's
  // kernels to another, whose launches pass other arguments).
  std::string key_text = model_key + "\nsm_" + std::to_string(arch) + "\n" + nvrtc_version() + "\n" +
                         cuda_kernel_source_hash() + "\n";
  for (const std::string& o : opts) key_text += o + "\n";
  for (const std::string& e : expressions) key_text += e + "\n";
  const std::string key = fnv1a_hex(key_text);
  CudaKernelObject k;
  const auto start = std::chrono::steady_clock::now();
  const std::string path = cached_file(
      key, ".cubin",
      [&](const std::string& out) {
        std::string origin = source.origin;
        for (std::size_t i = 0; (i = origin.find_first_of("\"\\", i)) != std::string::npos; i += 2) origin.insert(i, "\\");
        const NvrtcOutput o = nvrtc_compile("#include \"odeatlas_model.hpp\"\n#include \"src/backends/cuda_kernels.cuh\"\n",
                                            source.origin + " (CUDA kernels)",
                                            {{"odeatlas_model.hpp", "#line 1 \"" + origin + "\"\n" + source.text + "\n"}}, arch,
                                            expressions, opts);
        write_object(out, o);
      },
      k.built);
  read_object(path, k);
  if (k.lowered.size() != expressions.size()) throw InputError(path + ": holds other kernels than asked for (remove it)");
  k.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return k;
}

std::vector<std::string> all_kernel_expressions(const std::string& type, bool variational) {
  std::vector<std::string> out;
  AllMethods::for_each([&](auto method) {
    const std::string m = decltype(method)::type::cxx_type;
    for (const bool tangent : variational ? std::vector<bool>{false, true} : std::vector<bool>{false}) {
      const std::string model = tangent ? "odeatlas::Tangent<" + type + ">" : type;
      for (const char* transient : {"fixed", "early_stop"}) {
        for (const int blocks : {1, occupancy_blocks(tangent)}) out.push_back(batch_kernel_expression(m, model, blocks, transient));
        out.push_back(ring_kernel_expression(m, model, occupancy_blocks(tangent), transient));
      }
    }
    out.push_back(trace_kernel_expression(m, type));
  });
  return out;
}

std::vector<std::string> kernel_resources(const CudaKernelObject& k) {
  std::vector<std::string> out(k.lowered.size(), "no report");
  std::istringstream log(k.log);
  std::string properties;
  int current = -1;
  for (std::string line_text; std::getline(log, line_text);) {
    if (line_text.find("Compiling entry function '") != std::string::npos) {
      const std::size_t a = line_text.find('\'') + 1, b = line_text.find('\'', a);
      const std::string name = line_text.substr(a, b - a);
      current = -1;
      for (std::size_t i = 0; i < k.lowered.size(); ++i)
        if (k.lowered[i] == name) current = static_cast<int>(i);
      properties.clear();
    } else if (current >= 0 && line_text.find("bytes stack frame") != std::string::npos) {
      properties = line_text.substr(line_text.find_first_not_of(" .ptxas\t"));
    } else if (current >= 0 && line_text.find("Used ") != std::string::npos) {
      const std::size_t a = line_text.find("Used ") + 5, b = line_text.find(" registers");
      out[std::size_t(current)] = line_text.substr(a, b - a) + " registers, " + properties;
      current = -1;
    }
  }
  return out;
}

}  // namespace odeatlas

#include "rtgs/dataset/imgio.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

namespace rtgs::imgio {
namespace {

using DecodeFn = int (*)(const std::vector<uchar>*, int, cv::Mat*, std::string*);
using WriteFn = int (*)(const std::string*, const cv::Mat*, const std::vector<int>*, std::string*);
using EncodeFn = int (*)(const std::string*, const cv::Mat*, std::vector<uchar>*, const std::vector<int>*, std::string*);

struct Plugin {
  DecodeFn decode = nullptr;
  WriteFn write = nullptr;
  EncodeFn encode = nullptr;
  std::string error;
};

// RTGS_IMGCODECS names the plug-in; else the dynamic linker's search (the executable's RUNPATH
// holds the build tree's or the install tree's lib/).
const Plugin& plugin() {
  static Plugin p;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("RTGS_IMGCODECS");
    const std::string name = env && *env ? env : "librtgs_imgcodecs.so";
    void* h = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = ::dlerror();
      p.error = "cannot load the image codecs (" + name + "): " + (e ? e : "unknown error") +
                " (set RTGS_IMGCODECS to the path of librtgs_imgcodecs.so)";
      return;
    }
    p.decode = reinterpret_cast<DecodeFn>(::dlsym(h, "rtgs_imgcodecs_decode"));
    p.write = reinterpret_cast<WriteFn>(::dlsym(h, "rtgs_imgcodecs_write"));
    p.encode = reinterpret_cast<EncodeFn>(::dlsym(h, "rtgs_imgcodecs_encode"));
    if (!p.decode || !p.write || !p.encode) p.error = name + " lacks the rtgs_imgcodecs_* entry points";
  });
  if (!p.error.empty()) throw Error(p.error);
  return p;
}

}  // namespace

cv::Mat imdecode(const std::vector<uchar>& bytes, int flags) {
  cv::Mat m;
  std::string err;
  if (plugin().decode(&bytes, flags, &m, &err) < 0) throw Error(err);
  return m;
}

bool imwrite(const std::string& path, const cv::Mat& m, const std::vector<int>& params) {
  std::string err;
  const int rc = plugin().write(&path, &m, &params, &err);
  if (rc < 0) throw Error(err);
  return rc == 1;
}

bool imencode(const std::string& ext, const cv::Mat& m, std::vector<uchar>& buf, const std::vector<int>& params) {
  std::string err;
  const int rc = plugin().encode(&ext, &m, &buf, &params, &err);
  if (rc < 0) throw Error(err);
  return rc == 1;
}

}  // namespace rtgs::imgio

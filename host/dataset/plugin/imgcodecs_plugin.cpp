// librtgs_imgcodecs.so: OpenCV's image codecs behind three C-named entry points for
// rtgs::imgio (imgio.cpp), which loads this library on first use. Exceptions stay inside.
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

extern "C" {

// 1: done; 0: OpenCV reported failure; -1: OpenCV threw (message in *err).
__attribute__((visibility("default"))) int rtgs_imgcodecs_decode(const std::vector<uchar>* bytes, int flags,
                                                                 cv::Mat* out, std::string* err) {
  try {
    *out = cv::imdecode(*bytes, flags);
    return out->empty() ? 0 : 1;
  } catch (const cv::Exception& e) {
    *err = e.what();
    return -1;
  }
}

__attribute__((visibility("default"))) int rtgs_imgcodecs_write(const std::string* path, const cv::Mat* m,
                                                                const std::vector<int>* params, std::string* err) {
  try {
    return cv::imwrite(*path, *m, *params) ? 1 : 0;
  } catch (const cv::Exception& e) {
    *err = e.what();
    return -1;
  }
}

__attribute__((visibility("default"))) int rtgs_imgcodecs_encode(const std::string* ext, const cv::Mat* m,
                                                                 std::vector<uchar>* buf, const std::vector<int>* params,
                                                                 std::string* err) {
  try {
    return cv::imencode(*ext, *m, *buf, *params) ? 1 : 0;
  } catch (const cv::Exception& e) {
    *err = e.what();
    return -1;
  }
}
}

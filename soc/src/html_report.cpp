// report.html (see html_report.hpp): the page template with Chart.js, report.js and the run's
// data (one JSON document, images as base64 PNG data URIs) substituted into it.
#include "rtgs/soc/html_report.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rtgs/dataset/imgio.hpp"
#include <opencv2/imgproc.hpp>

namespace rtgs::soc {
namespace assets {
std::string chartjs();
std::string report_template();
std::string report_js();
}  // namespace assets

namespace {

// The Gantt chart draws at most this many subtiles (the earliest); more make the page slow.
constexpr size_t kMaxScheduleSubtiles = 6000;

std::string base64(const std::vector<uint8_t>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t b = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0u) |
                       (i + 2 < in.size() ? uint32_t(in[i + 2]) : 0u);
    out += t[(b >> 18) & 63];
    out += t[(b >> 12) & 63];
    out += i + 1 < in.size() ? t[(b >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[b & 63] : '=';
  }
  return out;
}

std::string png_uri(const std::vector<uint8_t>& png) { return "data:image/png;base64," + base64(png); }

std::string png_uri(const cv::Mat& m) {
  std::vector<uint8_t> buf;
  if (!imgio::imencode(".png", m, buf)) throw std::runtime_error("report.html: PNG encoding failed");
  return png_uri(buf);
}

nlohmann::json snapshot_json(const IterationSnapshot& s) {
  nlohmann::json j;
  j["frame"] = s.frame;
  j["width"] = s.width;
  j["height"] = s.height;
  if (s.width > 0 && s.height > 0 && s.visited.size() == size_t(s.width) * size_t(s.height)) {
    const uint32_t vmax = std::max<uint32_t>(1, *std::max_element(s.visited.begin(), s.visited.end()));
    double sum = 0;
    cv::Mat gray(s.height, s.width, CV_8UC1);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const uint32_t v = s.visited[size_t(y) * size_t(s.width) + size_t(x)];
        sum += v;
        gray.at<uint8_t>(y, x) = uint8_t(std::lround(255.0 * double(v) / double(vmax)));
      }
    cv::Mat heat, bar(1, 256, CV_8UC1), bar_c;
    cv::applyColorMap(gray, heat, cv::COLORMAP_VIRIDIS);
    for (int i = 0; i < 256; ++i) bar.at<uint8_t>(0, i) = uint8_t(i);
    cv::applyColorMap(bar, bar_c, cv::COLORMAP_VIRIDIS);
    j["visited_max"] = vmax;
    j["visited_mean"] = sum / double(s.visited.size());
    j["heatmap"] = png_uri(heat);
    j["colorbar"] = png_uri(bar_c);
  }
  j["re_count"] = s.re_count;
  j["duration_ns"] = s.duration_ns;
  std::vector<const IterationSnapshot::Subtile*> order;
  for (const auto& e : s.schedule) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->start_ns < b->start_ns; });
  nlohmann::json sched = nlohmann::json::array();
  for (size_t i = 0; i < order.size() && i < kMaxScheduleSubtiles; ++i) {
    const auto& e = *order[i];
    sched.push_back({e.re, e.subtile, e.start_ns, e.bp_start_ns, e.bp_end_ns, e.end_ns});
  }
  j["schedule"] = sched;  // [re, subtile, start, bp start, bp end, end] (ns)
  j["schedule_total"] = s.schedule.size();
  return j;
}

void replace_once(std::string& s, const std::string& key, const std::string& value) {
  const size_t p = s.find(key);
  if (p == std::string::npos) throw std::logic_error("report.html template lacks " + key);
  s.replace(p, key.size(), value);
}

}  // namespace

std::string html_report(const HtmlReportInputs& in) {
  if (!in.report) throw std::invalid_argument("html_report: no report");
  nlohmann::json d;
  d["report"] = *in.report;
  auto pts = [](const std::vector<std::array<double, 3>>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : v) a.push_back({p[0], p[1], p[2]});
    return a;
  };
  d["trajectory"] = {{"estimate", pts(in.estimate)}, {"ground_truth", pts(in.ground_truth)}};
  nlohmann::json renders = nlohmann::json::array();
  for (const auto& r : in.renders)
    renders.push_back({{"frame", r.frame}, {"psnr", r.psnr}, {"ssim", r.ssim}, {"src", png_uri(r.png)}});
  d["renders"] = renders;
  d["snapshot"] = in.snapshot && in.snapshot->taken ? snapshot_json(*in.snapshot) : nlohmann::json(nullptr);
  // Inside <script type="application/json">: no "</" may appear ("<\/" is the same JSON).
  std::string data = d.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  for (size_t p = 0; (p = data.find("</", p)) != std::string::npos; p += 3) data.replace(p, 2, "<\\/");
  std::string page = assets::report_template();
  replace_once(page, "/*@CHARTJS@*/", assets::chartjs());
  replace_once(page, "/*@REPORT_JS@*/", assets::report_js());
  replace_once(page, "/*@DATA@*/", data);
  return page;
}

void write_html_report(const std::string& path, const HtmlReportInputs& in) {
  const std::string page = html_report(in);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary);
    os.write(page.data(), std::streamsize(page.size()));
    if (!os) throw std::runtime_error(fmt::format("cannot write '{}'", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write '{}': {}", path, ec.message()));
}

}  // namespace rtgs::soc

#include "film/comparison_report.h"

#include <fmt/format.h>

#include <cmath>

#include "core/json.h"
#include "core/markup.h"

namespace illum {
namespace {

std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.6g}", v);
}

std::string percent(size_t count, size_t total) {
  return fmt::format("{:.3g}", total ? 100.0 * double(count) / double(total) : 0.0);
}

// Appends `part` to `s`, with `separator` between parts.
void append(std::string& s, const std::string& part, const char* separator) {
  if (!s.empty()) s += separator;
  s += part;
}

std::string joined(const std::vector<float>& values) {
  std::string s;
  for (float v : values) append(s, number(v), ", ");
  return s;
}

// --- JSON

std::string jsonString(const std::string& s) { return jsonQuote(s); }

std::string jsonNumber(double v) {
  if (std::isnan(v)) return "\"nan\"";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  return fmt::format("{:.9g}", v);
}

// A small writer of nested objects, keys in insertion order.
class JsonWriter {
 public:
  JsonWriter& key(const std::string& k) {
    comma();
    out_ += jsonString(k) + ": ";
    fresh_ = true;
    return *this;
  }
  JsonWriter& value(double v) { return raw(jsonNumber(v)); }
  JsonWriter& value(size_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(int v) { return raw(std::to_string(v)); }
  JsonWriter& value(bool v) { return raw(v ? "true" : "false"); }
  JsonWriter& value(const std::string& v) { return raw(jsonString(v)); }
  JsonWriter& value(const char* v) { return raw(jsonString(v)); }
  JsonWriter& null() { return raw("null"); }
  JsonWriter& beginObject() { return open('{'); }
  JsonWriter& endObject() { return close('}'); }
  JsonWriter& beginArray() { return open('['); }
  JsonWriter& endArray() { return close(']'); }
  template <typename T>
  JsonWriter& field(const std::string& k, const T& v) {
    return key(k).value(v);
  }
  std::string str() const { return out_ + "\n"; }

 private:
  void comma() {
    if (!fresh_) out_ += ", ";
    fresh_ = false;
  }
  JsonWriter& raw(const std::string& s) {
    comma();
    out_ += s;
    return *this;
  }
  JsonWriter& open(char c) {
    comma();
    out_ += c;
    fresh_ = true;
    return *this;
  }
  JsonWriter& close(char c) {
    out_ += c;
    fresh_ = false;
    return *this;
  }
  std::string out_;
  bool fresh_ = true;
};

void writeThresholds(JsonWriter& j, const CompareResult& r, bool counts,
                     const CompareThresholds& t) {
  j.key("thresholds").beginObject();
  j.field("counts_in_verdict", counts).field("outcome", outcomeName(r.outcome));
  j.field("width", r.width).field("height", r.height).field("x0", r.x0).field("y0", r.y0);
  j.key("channels").beginArray();
  for (const auto& n : r.channelNames) j.value(n);
  j.endArray();
  j.field("mean_error", r.meanError).field("rms_error", r.rmsError).field("psnr", r.psnr);
  j.key("max_error").beginObject();
  j.field("value", r.maxError).field("x", r.maxX).field("y", r.maxY);
  j.field("channel", r.maxChannelName);
  j.field("reference", double(r.maxReference)).field("test", double(r.maxTest));
  j.key("reference_pixel").beginArray();
  for (float v : r.maxPixelReference) j.value(double(v));
  j.endArray().key("test_pixel").beginArray();
  for (float v : r.maxPixelTest) j.value(double(v));
  j.endArray().endObject();
  j.field("pixels", r.totalPixels).field("warned_pixels", r.warnedPixels);
  j.field("failed_pixels", r.failedPixels).field("nonfinite_pixels", r.nonFinitePixels);
  j.key("limits").beginObject();
  j.field("fail", t.fail).field("failrelative", t.failRelative).field("failpercent", t.failPercent);
  j.field("hardfail", t.hardFail).field("allowfailures", t.allowFailures);
  j.field("warn", t.warn).field("warnrelative", t.warnRelative).field("warnpercent", t.warnPercent);
  j.field("hardwarn", t.hardWarn).endObject();
  j.key("per_channel").beginArray();
  for (const auto& ce : r.perChannel)
    j.beginObject()
        .field("name", ce.name)
        .field("mean_error", ce.meanError)
        .field("max_error", ce.maxError)
        .endObject();
  j.endArray().endObject();
}

void writeFlip(JsonWriter& j, const ImageComparison& c, const FlipOptions& o) {
  j.key("flip").beginObject();
  const FlipResult& f = *c.flip;
  j.field("kind", f.hdr ? "HDR" : "LDR").field("pixels_per_degree", o.pixelsPerDegree);
  j.field("mean", f.mean).field("median", f.median).field("max", f.max);
  j.field("max_x", f.maxX).field("max_y", f.maxY);
  if (f.hdr) {
    j.field("tone_mapper", toneMapperName(o.toneMapper));
    j.field("start_exposure", f.startExposure).field("stop_exposure", f.stopExposure);
    j.field("exposures", f.exposures);
  }
  j.key("fail_mean_over");
  if (std::isnan(c.flipFail))
    j.null();
  else
    j.value(c.flipFail);
  j.field("outcome", outcomeName(c.flipOutcome)).endObject();
}

void writeStatistical(JsonWriter& j, const ImageComparison& c) {
  const StatisticalResult& s = *c.statistical;
  j.key("statistical").beginObject();
  j.field("outcome", outcomeName(s.outcome)).field("alpha", s.alpha);
  j.field("tests", s.tests).field("per_test_alpha", s.perTestAlpha);
  j.field("allowed_fail_fraction", s.allowedFailFraction);
  if (c.statisticalReference) j.field("reference", c.statisticalReference->source);
  j.field("test_variance", s.testVariance);
  j.key("channels").beginArray();
  for (const auto& n : s.channels) j.value(n);
  j.endArray();
  j.field("failed_pixels", s.failedPixels).field("allowed_pixels", s.allowedPixels);
  j.field("median_relative_noise", s.medianRelativeNoise);
  j.key("scales").beginArray();
  for (const auto& sc : s.scales)
    j.beginObject()
        .field("block_size", sc.blockSize)
        .field("blocks", sc.blocks)
        .field("tests", sc.tests)
        .field("failed", sc.failedBlocks)
        .field("allowed", sc.allowedBlocks)
        .field("smallest_p", sc.smallestP)
        .field("worst_x", sc.worstX)
        .field("worst_y", sc.worstY)
        .field("worst_channel", sc.worstChannel)
        .field("worst_relative_difference", sc.worstDifference)
        .endObject();
  j.endArray().key("p_value_histogram").beginArray();
  for (size_t v : s.pValueHistogram) j.value(v);
  j.endArray().endObject();
}

// --- XML

// One line saying why a case did not pass.
std::string failureSummary(const ImageComparison& c) {
  if (!c.error.empty()) return c.error;
  std::string s;
  const auto add = [&](const std::string& part) { append(s, part, "; "); };
  if (c.thresholds && c.thresholds->outcome >= CompareOutcome::Warn &&
      (c.thresholdsCount || c.thresholds->nonFinitePixels > 0))
    add(c.thresholds->message);
  if (c.flip && c.flipOutcome == CompareOutcome::Fail)
    add(fmt::format("FLIP mean {:.6g} over {:g}", c.flip->mean, c.flipFail));
  if (c.statistical && c.statistical->outcome != CompareOutcome::Pass)
    add("statistical test " + c.statistical->message);
  return s.empty() ? outcomeName(c.outcome) : s;
}

}  // namespace

CompareOutcome overallOutcome(const std::vector<ImageComparison>& cases) {
  CompareOutcome o = CompareOutcome::Pass;
  for (const auto& c : cases) o = worse(o, c.outcome);
  return o;
}

std::string comparisonText(const ImageComparison& c, const ComparisonOptions& options,
                           bool withError) {
  std::string s = fmt::format("Comparing \"{}\" and \"{}\"\n", c.referencePath, c.testPath);
  if (!c.secondReferencePath.empty())
    s += fmt::format("  second reference \"{}\"\n", c.secondReferencePath);
  if (c.thresholds && c.thresholds->outcome != CompareOutcome::NotComparable) {
    const CompareResult& r = *c.thresholds;
    std::string names;
    for (const auto& n : r.channelNames) append(names, n, " ");
    // A crop or tile says where it lies: every coordinate below is the image's.
    const std::string at =
        r.x0 != 0 || r.y0 != 0 ? fmt::format(" at ({}, {})", r.x0, r.y0) : std::string();
    s += fmt::format("  {}x{}{}, {} channels ({})\n", r.width, r.height, at, r.channelNames.size(),
                     names);
    s += fmt::format("  Mean error = {}\n  RMS error = {}\n  Peak SNR = {}\n", number(r.meanError),
                     number(r.rmsError), number(r.psnr));
    s += fmt::format("  Max error  = {}", number(r.maxError));
    if (r.maxError != 0)
      s += fmt::format(" @ ({}, {}, {})  values are {} vs {}", r.maxX, r.maxY, r.maxChannelName,
                       joined(r.maxPixelReference), joined(r.maxPixelTest));
    s += "\n";
    const CompareThresholds& t = options.thresholds;
    s += fmt::format("  {} pixels ({}%) over {:g}{}\n", r.warnedPixels,
                     percent(r.warnedPixels, r.totalPixels), t.warn,
                     t.warnRelative > 0 ? fmt::format(" and relative {:g}", t.warnRelative) : "");
    s += fmt::format("  {} pixels ({}%) over {:g}{}\n", r.failedPixels,
                     percent(r.failedPixels, r.totalPixels), t.fail,
                     t.failRelative > 0 ? fmt::format(" and relative {:g}", t.failRelative) : "");
    if (r.nonFinitePixels)
      s += fmt::format("  {} pixels with NaN or Inf (always a failure)\n", r.nonFinitePixels);
    if (!c.thresholdsCount)
      s += fmt::format("  (thresholds alone would say {}; not part of the statistical verdict)\n",
                       outcomeName(r.outcome));
  }
  if (c.flip) {
    const FlipResult& f = *c.flip;
    const FlipOptions& o = options.flipOptions;
    s += f.hdr ? fmt::format("  HDR-FLIP ({}, {:.4g} PPD, exposures {:.3g} to {:.3g} in {} steps)",
                             toneMapperName(o.toneMapper), o.pixelsPerDegree, f.startExposure,
                             f.stopExposure, f.exposures)
               : fmt::format("  LDR-FLIP ({:.4g} PPD)", o.pixelsPerDegree);
    s += fmt::format(": mean {:.6g}, median {:.6g}, max {:.6g} @ ({}, {})", f.mean, f.median, f.max,
                     f.maxX, f.maxY);
    if (!std::isnan(c.flipFail))
      s += fmt::format("; {} over {:g}", c.flipOutcome == CompareOutcome::Fail ? "mean is" : "not",
                       c.flipFail);
    s += "\n";
  } else if (!c.flipError.empty()) {
    s += "  FLIP not computed: " + c.flipError + "\n";
  }
  if (c.statistical && c.statistical->outcome != CompareOutcome::NotComparable) {
    const StatisticalResult& st = *c.statistical;
    std::string channels;
    for (const auto& n : st.channels) append(channels, n, " ");
    s += fmt::format(
        "  Statistical test of {} (Welch): alpha {:g} over {} tests, Sidak-corrected to {:.3g} per "
        "test\n",
        channels, st.alpha, st.tests, st.perTestAlpha);
    if (c.statisticalReference)
      s += fmt::format("    reference: {}; test variance: {}\n", c.statisticalReference->source,
                       st.testVariance);
    s += fmt::format("    median noise of a test pixel: {:.3g}% of its value\n",
                     100.0 * st.medianRelativeNoise);
    for (const auto& sc : st.scales) {
      const std::string what = sc.blockSize == 1 ? std::string("per pixel")
                                                 : fmt::format("blocks of {0}x{0}", sc.blockSize);
      s += fmt::format(
          "    {:<16} {} of {} failed (allowed {}), smallest p {:.3g} at ({}, {}) {} "
          "({:+.3g}%)\n",
          what + ":", sc.failedBlocks, sc.blocks, sc.allowedBlocks, sc.smallestP, sc.worstX,
          sc.worstY, sc.worstChannel, 100.0 * sc.worstDifference);
    }
    std::string hist;
    for (size_t v : st.pValueHistogram) append(hist, std::to_string(v), " ");
    s += "    p-value histogram (per pixel and channel, tenths from 0 to 1): " + hist + "\n";
    s += "    " + st.message + "\n";
  }
  if (withError && !c.error.empty()) s += "  error: " + c.error + "\n";
  s += std::string(outcomeName(c.outcome)) + "\n";
  return s;
}

std::string comparisonJson(const std::vector<ImageComparison>& cases,
                           const ComparisonOptions& options) {
  JsonWriter j;
  const CompareOutcome overall = overallOutcome(cases);
  j.beginObject().field("version", 1).field("outcome", outcomeName(overall));
  j.field("exit_code", int(overall));
  j.key("cases").beginArray();
  for (const auto& c : cases) {
    j.beginObject().field("name", c.name).field("reference", c.referencePath);
    j.field("test", c.testPath);
    if (!c.secondReferencePath.empty()) j.field("second_reference", c.secondReferencePath);
    j.field("outcome", outcomeName(c.outcome)).field("exit_code", int(c.outcome));
    j.field("seconds", c.seconds);
    if (!c.error.empty()) j.field("error", c.error);
    if (c.thresholds && c.thresholds->outcome != CompareOutcome::NotComparable)
      writeThresholds(j, *c.thresholds, c.thresholdsCount, options.thresholds);
    if (c.flip) writeFlip(j, c, options.flipOptions);
    if (c.statistical && c.statistical->outcome != CompareOutcome::NotComparable)
      writeStatistical(j, c);
    j.endObject();
  }
  j.endArray().endObject();
  return j.str();
}

std::string comparisonJunit(const std::vector<ImageComparison>& cases,
                            const ComparisonOptions& options, const std::string& suite) {
  size_t failures = 0, errors = 0;
  double seconds = 0;
  for (const auto& c : cases) {
    failures += c.outcome == CompareOutcome::Fail;
    errors += c.outcome >= CompareOutcome::NotComparable;
    seconds += c.seconds;
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites tests=\"{}\" failures=\"{}\" errors=\"{}\" time=\"{:.3f}\">\n",
                   cases.size(), failures, errors, seconds);
  x += fmt::format(
      "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"0\" "
      "time=\"{:.3f}\">\n",
      markupEscape(suite), cases.size(), failures, errors, seconds);
  for (const auto& c : cases) {
    x += fmt::format("    <testcase classname=\"illum.compare\" name=\"{}\" time=\"{:.3f}\">\n",
                     markupEscape(c.name), c.seconds);
    const std::string summary = markupEscape(failureSummary(c));
    if (c.outcome == CompareOutcome::Fail)
      x += fmt::format("      <failure type=\"FAILURE\" message=\"{}\">{}</failure>\n", summary,
                       summary);
    else if (c.outcome >= CompareOutcome::NotComparable)
      x += fmt::format("      <error type=\"{}\" message=\"{}\">{}</error>\n",
                       outcomeName(c.outcome), summary, summary);
    x += "      <system-out>" + markupEscape(comparisonText(c, options)) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace illum

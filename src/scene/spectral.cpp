#include "scene/spectral.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include "scene/text_lexer.h"

namespace illum {

float SpectralCurve::evaluate(float lambda) const {
  if (wavelengths.empty()) return 0.0f;
  if (lambda <= wavelengths.front()) return values.front();
  if (lambda >= wavelengths.back()) return values.back();
  size_t i = size_t(std::upper_bound(wavelengths.begin(), wavelengths.end(), lambda) -
                    wavelengths.begin());
  float l0 = wavelengths[i - 1], l1 = wavelengths[i];
  float t = (lambda - l0) / (l1 - l0);
  return values[i - 1] * (1 - t) + values[i] * t;
}

SpectralCurve parseRflText(std::string_view input, std::string_view fileName,
                           Diagnostics& diagnostics) {
  std::string_view text = lex::stripBom(input);
  std::string file(fileName);
  std::vector<std::pair<float, float>> samples;
  std::vector<uint32_t> sampleLines;
  SpectralCurve curve;
  std::vector<std::string_view> toks;
  const char* p = text.data();
  const char* e = p + text.size();
  uint32_t line = 1;
  while (p < e) {
    uint32_t physical;
    bool unterminated;
    const char* le = lex::logicalLineEnd(p, e, physical, unterminated);
    const char* b = lex::skipBlank(p, le);
    if (b < le && *b != '!' && *b != '#') {
      lex::tokenize(b, le, toks);
      float lambda = 0, value = 0;
      if (toks.size() == 2 && (toks[0] == "n" || toks[0] == "k") &&
          lex::parseFloat(toks[1], value)) {
        curve.metadata.emplace_back(std::string(toks[0]), value);
        diagnostics.warn(file, int(line), 1,
                         fmt::format("'{}' line kept as metadata, not used (§3.2)", toks[0]),
                         "rfl-nk");
      } else if (toks.size() == 2 && lex::parseFloat(toks[0], lambda) &&
                 lex::parseFloat(toks[1], value) && std::isfinite(lambda) && std::isfinite(value)) {
        if (lambda < 0) {
          diagnostics.warn(file, int(line), 1, "negative wavelength rejected", "rfl-syntax");
        } else {
          samples.emplace_back(lambda, value);
          sampleLines.push_back(line);
        }
      } else {
        auto pos = lex::locate(text.data(), p, line, b);
        diagnostics.warn(file, int(pos.line), int(pos.column),
                         "unrecognised line skipped (expected 'wavelength value')", "rfl-syntax");
      }
    }
    line += physical;
    p = le < e ? le + 1 : e;
  }
  std::vector<size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return samples[a].first < samples[b].first; });
  for (size_t k : order) {
    if (!curve.wavelengths.empty() && curve.wavelengths.back() == samples[k].first) {
      diagnostics.warn(file, int(sampleLines[k]), 1,
                       fmt::format("duplicate wavelength {} rejected", samples[k].first),
                       "rfl-syntax");
      continue;
    }
    curve.wavelengths.push_back(samples[k].first);
    curve.values.push_back(samples[k].second);
  }
  return curve;  // (an empty one is said once by its user, with the line that named it)
}

std::optional<SpectralCurve> parseRflFile(const std::string& path, Diagnostics& diagnostics) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRflText(ss.str(), path, diagnostics);
}

namespace {

// Piecewise Gaussian lobe of the Wyman-Sloan-Shirley fit (§3.3).
double lobe(double l, double mu, double s1, double s2) {
  double t = (l - mu) / (l < mu ? s1 : s2);
  return std::exp(-0.5 * t * t);
}
double cieX(double l) {
  return 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
         0.065 * lobe(l, 501.1, 20.4, 26.2);
}
double cieY(double l) {
  return 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
}
double cieZ(double l) {
  return 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
}

}  // namespace

Vec3f spectrumToXyz(const SpectralCurve& curve, float factor) {
  // 1 nm steps over 360-830 nm. Each channel is normalised by its own integral, so R == 1
  // maps to exactly (1,1,1) (the fit's integrals differ slightly from each other).
  double x = 0, y = 0, z = 0, nx = 0, ny = 0, nz = 0;
  for (int l = 360; l <= 830; ++l) {
    double r = curve.evaluate(float(l));
    double cx = cieX(l), cy = cieY(l), cz = cieZ(l);
    x += r * cx;
    y += r * cy;
    z += r * cz;
    nx += cx;
    ny += cy;
    nz += cz;
  }
  return Vec3f(float(x / nx), float(y / ny), float(z / nz)) * factor;
}

Vec3f xyzToLinearRec709(const Vec3f& c) {
  // §3.4: Bradford E -> D65 folded into XYZ(D65) -> Rec.709.
  return {3.1466577f * c.x - 1.6664638f * c.y - 0.4801939f * c.z,
          -0.9955216f * c.x + 1.9557567f * c.y + 0.0397649f * c.z,
          0.0635948f * c.x - 0.2145632f * c.y + 1.1509684f * c.z};
}

}  // namespace illum

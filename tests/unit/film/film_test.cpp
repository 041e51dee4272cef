// The film's exact sums: any split of a pixel's samples sums to the same bits, the resolved
// values are the means, merges and checkpoints keep every bit.
#include "film/film.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <random>

#include "core/exact_sum.h"
#include "film/checkpoint.h"
#include "film_test_util.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

TEST(ExactSum, RoundsOnceToTheFractionGrid) {
  EXPECT_EQ(toExact(1.0, kRadianceFrac), ExactSum(1) << kRadianceFrac);
  EXPECT_EQ(toExact(-0.5, 4), ExactSum(-8));
  EXPECT_EQ(toExact(0.0, 56), 0);
  EXPECT_EQ(toExact(3.0 / 16, 2), 1);  // 0.1875 = 0.75 quarters: rounds to 1 quarter
  EXPECT_EQ(toExact(1.0 / 8, 2), 1);   // 0.5 quarters: ties away from zero
  EXPECT_EQ(toExact(-1.0 / 8, 2), -1);
  EXPECT_EQ(toExact(1e-300, 56), 0);          // far below the grid
  EXPECT_EQ(toExact(NAN, kRadianceFrac), 0);  // never passed; harmless if a bug does
  EXPECT_EQ(toExact(-INFINITY, kRadianceFrac), 0);
  EXPECT_EQ(toExact(0x1p39, kRadianceFrac), ExactSum(1) << (39 + kRadianceFrac));
  EXPECT_DOUBLE_EQ(fromExact(toExact(0.1f, kRadianceFrac), kRadianceFrac), double(0.1f));
}

// The branch-free path for ordinary values rounds as the mantissa shift does: random values
// over a wide range of exponents, exact ties and their neighbours, and values on both sides of
// the limit where toExact() changes paths, for each fraction the film uses.
TEST(ExactSum, FastPathRoundsAsTheShiftOfTheBits) {
  std::mt19937_64 rng(11);
  for (int frac : {kRadianceFrac, kSquareFrac, kDistanceFrac, 4, 2, 0}) {
    std::vector<double> xs = {0.0, -0.0, 0x1p-1074, 0x1p-1022, 1.0, -1.0, 0.5, 0.75};
    for (int k = 0; k < 20000; ++k) {
      const double m = double(rng() >> 11) * 0x1p-53;  // [0, 1)
      const int e = int(rng() % 200) - 120;
      xs.push_back((k % 2 ? -1 : 1) * std::ldexp(m, e));
    }
    for (int64_t k : {int64_t(0), int64_t(1), int64_t(2), int64_t(12345), (int64_t(1) << 53) - 1,
                      int64_t(1) << 60, (int64_t(1) << 62) - 1})
      for (double t : {std::ldexp(double(k) + 0.5, -frac), std::ldexp(double(k), -frac)})
        for (double x : {t, std::nextafter(t, 0.0), std::nextafter(t, 1e300)}) {
          xs.push_back(x);
          xs.push_back(-x);
        }
    for (double limit : {std::ldexp(1.0, 62 - frac), std::ldexp(1.0, 61 - frac)})
      for (double x : {limit, std::nextafter(limit, 0.0), std::nextafter(limit, 1e300)})
        xs.push_back(x);
    for (double x : xs) {
      if (std::abs(x) * std::ldexp(1.0, frac) >= 0x1p126) continue;
      ASSERT_EQ(toExact(x, frac), detail::toExactByBits(x, frac)) << x << " frac " << frac;
    }
  }
}

// toExactFloat's shortcut for floats whose multiple of 2^-frac is already an integer gives
// toExact's value: random floats of every exponent and both signs, the range's ends and their
// neighbours, subnormals, zeros, infinities and NaN, for each fraction the film uses.
TEST(ExactSum, FloatShortcutIsTheRoundedValue) {
  std::mt19937 rng(3);
  for (int frac : {kRadianceFrac, kSquareFrac, kDistanceFrac, 4, 0}) {
    std::vector<float> xs = {0.0f, -0.0f, 0x1p-149f, 0x1p-126f, 1.0f, INFINITY, -INFINITY, NAN};
    for (int k = 0; k < 200000; ++k) xs.push_back(std::bit_cast<float>(uint32_t(rng())));
    for (int e : {23 - frac, 62 - frac, 22 - frac, 61 - frac})
      if (e > -126 && e < 127) {
        const float t = std::ldexp(1.0f, e);
        for (float x : {t, std::nextafter(t, 0.0f), std::nextafter(t, INFINITY)}) {
          xs.push_back(x);
          xs.push_back(-x);
        }
      }
    for (float x : xs) {
      if (std::isfinite(x) && std::abs(double(x)) * std::ldexp(1.0, frac) >= 0x1p126) continue;
      ASSERT_EQ(toExactFloat(x, frac), toExact(double(x), frac)) << x << " frac " << frac;
    }
  }
}

// fromExact's 64-bit conversion and power-of-two scale give ldexp(double(sum), -frac): sums
// on both sides of 2^63, of both signs, up to the 2^126 limit.
TEST(ExactSum, FromExactIsTheRoundedScaledSum) {
  std::mt19937_64 rng(5);
  std::vector<ExactSum> sums = {0,
                                1,
                                -1,
                                ExactSum(INT64_MAX),
                                ExactSum(INT64_MIN),
                                ExactSum(INT64_MAX) + 1,
                                ExactSum(INT64_MIN) - 1};
  for (int k = 0; k < 20000; ++k) {
    using U = unsigned __int128;
    const ExactSum v = ExactSum((U(rng()) << 64 | U(rng())) >> (rng() % 126 + 2));  // < 2^126
    sums.push_back(k % 2 ? -v : v);
  }
  for (int frac : {kRadianceFrac, kSquareFrac, kDistanceFrac, 0})
    for (ExactSum s : sums)
      ASSERT_EQ(fromExact(s, frac), std::ldexp(double(s), -frac)) << double(s) << " frac " << frac;
}

TEST(ExactSum, AnySplitOfTheSamplesGivesTheSameBits) {
  std::mt19937 rng(7);
  std::lognormal_distribution<float> radiance(-1.0f, 3.0f);  // fireflies and near-zeros
  std::vector<float> samples(4096);
  for (float& v : samples) v = radiance(rng);
  ExactSum sequential = 0;
  for (float v : samples) sequential += toExact(v, kRadianceFrac);
  for (size_t cut : {size_t(1), size_t(100), size_t(2049), size_t(4095)}) {
    ExactSum a = 0, b = 0;
    for (size_t i = 0; i < cut; ++i) a += toExact(samples[i], kRadianceFrac);
    for (size_t i = samples.size(); i-- > cut;)
      b += toExact(samples[i], kRadianceFrac);  // reversed
    EXPECT_EQ(a + b, sequential) << cut;
  }
  // A double sum of the same samples is not split-invariant (why the film does not use one).
  double forward = 0, backward = 0;
  for (float v : samples) forward += v;
  for (size_t i = samples.size(); i-- > 0;) backward += samples[i];
  EXPECT_NE(forward, backward);
}

SampleRecord sample(float r, float g, float b, float alpha = 1) {
  SampleRecord s;
  s.radiance = {r, g, b};
  s.alpha = alpha;
  return s;
}

TEST(Film, ResolvesMeansAndDropsInvalidSamples) {
  Film film(PixelRegion{2, 3, 4, 5}, FilmChannels{});
  EXPECT_EQ(film.pixels(), 4u);
  const size_t p = film.index(3, 4);
  EXPECT_TRUE(film.add(p, 0, sample(1, 2, 3)));
  EXPECT_TRUE(film.add(p, 1, sample(3, 2, 1, 0)));
  EXPECT_FALSE(film.add(p, 2, sample(NAN, 0, 0)));
  EXPECT_FALSE(film.add(p, 3, sample(2e12f, 0, 0)));
  EXPECT_EQ(film.count(p), 4u);
  EXPECT_EQ(film.minCount(), 0u);
  EXPECT_EQ(film.maxCount(), 4u);
  const FilmImage image = film.resolve(0);
  EXPECT_EQ(image.region, (PixelRegion{2, 3, 4, 5}));
  const float* px = image.rgba.at(1, 1);
  EXPECT_FLOAT_EQ(px[0], 1.0f);  // (1 + 3) / 4: dropped samples count as black
  EXPECT_FLOAT_EQ(px[1], 1.0f);
  EXPECT_FLOAT_EQ(px[3], 0.75f);  // alpha of the dropped samples still counts
  EXPECT_EQ(image.rgba.at(0, 0)[0], 0.0f);
}

TEST(Film, VarianceIsTheVarianceOfTheMean) {
  FilmChannels c;
  c.variance = true;
  Film film(PixelRegion{0, 0, 1, 1}, c);
  const float values[] = {1, 2, 3, 4, 10};
  for (uint32_t i = 0; i < 5; ++i) film.add(0, i, sample(values[i], 0, 0));
  const FilmImage image = film.resolve(aovBit(Aov::Variance) | aovBit(Aov::Spp));
  ASSERT_EQ(image.planes.size(), 4u);
  EXPECT_EQ(image.planes[0].name, "variance.R");
  // Sample variance (Σ(x - 4)² / 4 = 50 / 4), over n = 5.
  EXPECT_NEAR(image.planes[0].values[0], 12.5 / 5, 1e-6);
  EXPECT_EQ(image.planes[1].values[0], 0.0f);
  EXPECT_EQ(image.planes[3].name, "spp");
  EXPECT_EQ(image.planes[3].values[0], 5.0f);
}

// Fills `film` with pseudo-random samples [from, to) of every pixel.
void fill(Film& film, uint32_t from, uint32_t to) {
  const PixelRegion& r = film.region();
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      for (uint32_t s = from; s < to; ++s) {
        std::mt19937 rng(uint32_t(x * 7919 + y * 104729) ^ (s * 2654435761u));
        std::exponential_distribution<float> e(2.0f);
        SampleRecord rec = sample(e(rng), e(rng), e(rng), float(rng() % 2));
        rec.hasSurface = rng() % 4 != 0;
        rec.depth = e(rng) * 100;
        rec.position = {e(rng), -e(rng), e(rng)};
        rec.objectId = rng() % 5;
        rec.materialId = rng() % 7;
        rec.hasShading = rec.hasSurface;
        rec.albedo = {0.5f, 0.25f, 1.0f};
        rec.normal = {0, 1, 0};
        film.add(film.index(x, y), s, rec);
      }
}

FilmChannels allChannels() { return FilmChannels::forAovs((1u << kAovCount) - 1, true, true); }

TEST(Film, MergedSampleRangesAndTilesEqualOneFilm) {
  const PixelRegion full{0, 0, 9, 7};
  Film whole(full, allChannels());
  fill(whole, 0, 10);
  Film merged(full, allChannels());
  for (auto [from, to] : {std::pair{0u, 3u}, {3u, 4u}, {4u, 10u}}) {
    for (const PixelRegion& tile :
         {PixelRegion{0, 0, 9, 3}, PixelRegion{0, 3, 5, 7}, PixelRegion{5, 3, 9, 7}}) {
      Film part(tile, allChannels(), from);
      fill(part, from, to);
      merged.merge(part);
    }
  }
  EXPECT_EQ(merged.rawSums(), whole.rawSums());
  EXPECT_EQ(merged.rawCounters(), whole.rawCounters());
}

// A cleared film is a new one: no samples, ids unset, and the same sums once refilled.
TEST(Film, ClearedFilmIsANewFilm) {
  const PixelRegion region{0, 0, 6, 4};
  Film fresh(region, allChannels(), 2);
  Film reused(region, allChannels(), 2);
  fill(reused, 2, 9);
  ASSERT_NE(reused.rawSums(), fresh.rawSums());
  reused.clear();
  EXPECT_EQ(reused.rawSums(), fresh.rawSums());
  EXPECT_EQ(reused.rawCounters(), fresh.rawCounters());
  EXPECT_EQ(reused.sampleBegin(), 2u);
  fill(fresh, 2, 5);
  fill(reused, 2, 5);
  EXPECT_EQ(reused.rawSums(), fresh.rawSums());
  EXPECT_EQ(reused.rawCounters(), fresh.rawCounters());
}

class Checkpoint : public test::ScratchDir {};

TEST_F(Checkpoint, RoundTripsEveryBitAndRefusesDamage) {
  Film film(PixelRegion{1, 2, 6, 5}, allChannels(), 3);
  fill(film, 3, 8);
  const fs::path path = checkpointPath(dir() / "out.exr");
  EXPECT_EQ(path.filename(), "out.exr.checkpoint");
  ASSERT_EQ(writeCheckpoint(path, film, {{"seed", "4"}, {"sceneHash", "abc"}}), "");
  Film back;
  CheckpointFields fields;
  ASSERT_EQ(readCheckpoint(path, back, fields), "");
  EXPECT_EQ(fields["seed"], "4");
  EXPECT_EQ(fields["sceneHash"], "abc");
  EXPECT_EQ(back.region(), film.region());
  EXPECT_EQ(back.channels(), film.channels());
  EXPECT_EQ(back.sampleBegin(), 3u);
  EXPECT_EQ(back.rawSums(), film.rawSums());
  EXPECT_EQ(back.rawCounters(), film.rawCounters());

  EXPECT_NE(writeCheckpoint(path, film, {{"bad", "new\nline"}}), "");
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto refused = [&](const std::string& content, const char* why) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    const std::string err = readCheckpoint(path, back, fields);
    EXPECT_NE(err.find(why), std::string::npos) << err;
  };
  refused(bytes.substr(0, bytes.size() / 2), "truncated");
  std::string flipped = bytes;
  flipped[flipped.size() - 100] ^= 1;
  refused(flipped, "damaged");
  refused("P6 not a checkpoint", "not an illum checkpoint");
  EXPECT_NE(readCheckpoint(dir() / "missing.checkpoint", back, fields).find("no such file"),
            std::string::npos);
}

TEST(Aov, ParsesListsAndNamesTheKnownOnes) {
  uint32_t mask = 0;
  EXPECT_EQ(parseAovList("albedo, normal,spp", mask), "");
  EXPECT_EQ(mask, aovBit(Aov::Albedo) | aovBit(Aov::Normal) | aovBit(Aov::Spp));
  EXPECT_EQ(parseAovList("", mask), "");
  EXPECT_EQ(mask, 0u);
  const std::string err = parseAovList("albedo,nromal", mask);
  EXPECT_NE(err.find("nromal"), std::string::npos);
  EXPECT_NE(err.find("materialid"), std::string::npos) << "lists the known names";
}

}  // namespace
}  // namespace illum

#include "app/lookdev_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <future>
#include <iostream>

#include "core/version.h"
#include "imaging/imaging.h"
#include "lookdev/sweep.h"
#include "scene/text_lexer.h"

namespace illum {

namespace {

// What the MTL parser said of `keyword` if it keeps the statement without using it (unknown or
// ignored), else "".
std::string unusedStatement(const Diagnostics& diagnostics, const std::string& keyword) {
  for (const Diagnostic& d : diagnostics.all())
    if (d.category == "mtl-unknown:" + keyword ||
        d.category == "mtl-ignored:" + lex::toLower(keyword))
      return d.message;
  return {};
}

}  // namespace

const MtlMaterial* findMaterial(const MaterialLibrary& lib, const std::string& name,
                                std::string* error) {
  if (lib.library.materials.empty()) {
    *error = fmt::format("{} defines no material (newmtl)", lib.path.string());
    return nullptr;
  }
  const MtlMaterial* m = name.empty() ? &lib.library.materials.front() : lib.find(name);
  if (!m)
    *error =
        fmt::format("{} has no material '{}' (it has: {})", lib.path.string(), name, lib.names());
  return m;
}

std::string planCells(const LookdevOptions& opt, const MaterialLibrary& lib,
                      Diagnostics& diagnostics, LookdevPlan& plan) {
  plan = {};
  std::vector<const MtlMaterial*> chosen;
  std::vector<size_t> blocks;
  std::string missing;
  for (const std::string& name : opt.materials) {
    const MtlMaterial* m = findMaterial(lib, name, &missing);
    if (!m) return missing;
    chosen.push_back(m);
  }
  if (chosen.empty())
    for (const MtlMaterial& m : lib.library.materials) chosen.push_back(&m);
  if (chosen.empty() && !findMaterial(lib, "", &missing)) return missing;

  if (opt.sweeps.empty()) {
    for (const MtlMaterial* m : chosen) plan.cells.push_back({m->name, *m});
    plan.columns = opt.columns;
    return {};
  }
  if (opt.sweeps.size() > 2) return "--sweep: at most two (a grid)";
  if (opt.materials.size() > 1) return "--sweep varies one material: give one --material";
  std::vector<SweepAxis> axes;
  for (const std::string& s : opt.sweeps) {
    SweepAxis axis;
    if (std::string error = parseSweep(s, axis); !error.empty()) return error;
    axes.push_back(std::move(axis));
  }
  // Two sweeps of one statement: the second would replace the first's value in every cell.
  if (axes.size() == 2 && axes[0].statement() == axes[1].statement())
    return fmt::format("--sweep: two sweeps of {}; give its values in one (a grid needs two keys)",
                       axes[0].name());
  const MtlMaterial& base = *chosen.front();
  const size_t index = size_t(&base - lib.library.materials.data());
  const std::string& block = lib.blocks[index];
  const int firstLine = int(lib.blockLines[index]);
  const std::vector<Diagnostic> known = diagnostics.all();  // the library's own
  auto isKnown = [](const std::vector<Diagnostic>& list, const Diagnostic& d) {
    return std::any_of(list.begin(), list.end(), [&](const Diagnostic& k) {
      return k.file == d.file && k.line == d.line && k.message == d.message;
    });
  };
  const size_t n0 = axes[0].values.size(), n1 = axes.size() > 1 ? axes[1].values.size() : 1;
  for (size_t j = 0; j < n1; ++j)
    for (size_t i = 0; i < n0; ++i) {
      std::string text;
      int lines[2] = {0, 0};  // the swept values' lines in the file
      std::string error = applySweep(block, axes[0], i, text, &lines[0]);
      std::string label = axes[0].label(i);
      if (error.empty() && axes.size() > 1) {
        std::string both;
        error = applySweep(text, axes[1], j, both, &lines[1]);
        text = std::move(both);
        label += " " + axes[1].label(j);
      }
      // (A usage error as every other --sweep problem: exit 1.)
      if (!error.empty()) return fmt::format("{} (material '{}')", error, base.name);
      for (int& l : lines) l += firstLine - 1;
      Diagnostics cellDiagnostics;
      MtlMaterial m = lib.parseEdited(index, text, cellDiagnostics);
      // A statement the parser keeps but illum does not use (a typo, mostly: "Nss") would give
      // cells that do not differ; so would a value it cannot read ("Kd=1,2"), skipped with a
      // warning at its line.
      for (size_t a = 0; a < axes.size(); ++a) {
        const SweepAxis& axis = axes[a];
        if (std::string unused = unusedStatement(cellDiagnostics, axis.key); !unused.empty())
          return fmt::format("--sweep '{}': the cells would not differ ({})", axis.name(), unused);
        // d wins over Tr (obj-mtl-spec.md §4.2): a Tr sweep of a material with d changed nothing.
        if (axis.option.empty() && lex::toLower(axis.key) == "tr" && m.d)
          return fmt::format(
              "--sweep '{}': the cells would not differ (the material's d wins over Tr); sweep "
              "d instead",
              axis.name());
        for (const Diagnostic& d : cellDiagnostics.all())
          if (d.file == lib.path.string() && d.line == lines[a] && !isKnown(known, d)) {
            // (Refused here: not "ignored", nor what a render would use instead.)
            std::string_view why = d.message;
            if (why.ends_with("; ignored")) why.remove_suffix(9);
            if (d.category == "mtl-range" && why.rfind(": ") != std::string_view::npos)
              why = why.substr(0, why.rfind(": "));
            return fmt::format("--sweep '{}': {}", axis.label(a == 0 ? i : j), why);
          }
      }
      // The rest are the library's own warnings again, or new ones (a texture option's file):
      // each once.
      for (const Diagnostic& d : cellDiagnostics.all())
        if (!isKnown(diagnostics.all(), d)) diagnostics.add(d);
      plan.cells.push_back({base.name + " " + label, std::move(m)});
    }
  plan.columns = opt.columns > 0 ? opt.columns : axes.size() > 1 ? int(n0) : 0;
  return {};
}

std::string stageOptions(const LookdevOptions& opt, StageOptions& s) {
  auto shape = parseBallShape(opt.ball);
  if (!shape)
    return fmt::format("--ball '{}': expected sphere, shaderball, cube or plane", opt.ball);
  auto policy = parsePolicy(opt.policy);
  if (!policy)
    return fmt::format("--policy '{}': expected physical, classic or blender", opt.policy);
  s.geometry.shape = *shape;
  s.geometry.ground = !opt.noGround;
  s.geometry.check = opt.check;
  s.closeup = opt.closeup;
  s.env = opt.env;
  s.envRotation = opt.envRotation;
  s.envIntensity = opt.envIntensity;
  s.width = opt.width;
  s.height = opt.height;
  s.policy = *policy;
  return {};
}

std::unique_ptr<LookdevStage> buildStage(const StageOptions& stageOpt) {
  try {
    return std::make_unique<LookdevStage>(stageOpt);
  } catch (const StageError& e) {
    std::cerr << "illum lookdev: error: " << printable(e.what()) << '\n';
    return nullptr;
  }
}

RenderSettings lookdevSettings(const LookdevOptions& opt) {
  RenderSettings s;
  s.width = opt.width;
  s.height = opt.height;
  s.spp = opt.spp;
  s.maxDepth = opt.maxDepth;
  s.seed = opt.seed;
  s.threads = opt.threads;
  s.aovMask = aovBit(Aov::MaterialId);
  // Progressive passes that grow eightfold (1, 8, then up to 64 spp at a time) instead of
  // doubling: a pass of few samples per pixel fills a batch with a whole tile of pixels, whose
  // rays share no origins, and costs up to 30% more per sample than one whose batches hold many
  // samples of a few pixels, and each pass ends with a write (bench/README: 64 spp in 1, 8 and
  // 55 took 3.5% less than in 1, 4, 16 and 43). The first pass stays one sample.
  s.passGrowth = 8;
  s.maxPassSpp = 64;
  return s;
}

FilmImage renderCell(const LookdevStage& stage, const RenderSettings& settings,
                     RenderProgress* progress, const std::atomic<bool>* stop, int* threads) {
  Renderer renderer(stage.scene(), settings);
  if (threads) *threads = renderer.threads();
  Film film = renderer.makeFilm();
  for (int end : passEnds(settings)) {
    renderer.renderPass(film, end, progress, stop);
    if (stop && stop->load()) break;
  }
  return film.resolve(settings.aovMask);
}

std::vector<std::string> cellLabel(const LookdevCell& cell, const LookdevStage& stage) {
  std::string model = materialIllumLabel(cell.material);
  const std::string& summary = stage.ballInterpretation().summary;
  if (!summary.empty()) model += ": " + summary;
  return {cell.label, model, materialKeyValues(cell.material)};
}

ExrMetadata lookdevMetadata(const LookdevOptions& opt, const LookdevStage& stage, double seconds) {
  ExrMetadata meta;
  meta.renderTimeSeconds = float(seconds);
  meta.samplesPerPixel = opt.spp;
  meta.strings["software"] = std::string("illum ") + ILLUM_VERSION;
  meta.strings["illum/version"] = ILLUM_VERSION;
  meta.strings["illum/commandLine"] = opt.commandLine;
  meta.strings["illum/library"] = opt.library;
  meta.strings["illum/spp"] = std::to_string(opt.spp);
  meta.strings["illum/seed"] = std::to_string(opt.seed);
  meta.strings["illum/maxDepth"] = std::to_string(opt.maxDepth);
  meta.strings["illum/policy"] = opt.policy;
  meta.strings["illum/environment"] = stage.environmentSummary();
  meta.strings["illum/lookdevBall"] = ballShapeName(stage.options().geometry.shape);
  meta.strings["illum/lookdevGround"] = opt.noGround ? "none" : "illum 10 shadow matte";
  return meta;
}

std::string writeSheet(const std::filesystem::path& exr, const std::filesystem::path& png,
                       const std::vector<SheetCell>& cells, const SheetLayout& layout,
                       const ExrMetadata& metadata, std::string* textError) {
  const ImageRGBA sheet = composeSheet(cells, layout, textError);
  // The EXR and the PNG side by side (each its own atomic file): libpng compresses on one
  // thread while OpenEXR's pool takes the other.
  std::future<std::string> preview;
  if (!png.empty())
    preview = std::async(std::launch::async, [&] {
      PreviewRequest request;
      request.alpha = false;
      return writePreviewImage(png, sheet, request);
    });
  std::string err;
  if (!exr.empty())
    err = writeExrParts(exr, sheetParts(sheet, cells, layout), sheet.width, sheet.height, metadata);
  const std::string previewError = preview.valid() ? preview.get() : std::string();
  return err.empty() ? previewError : err;
}

std::filesystem::path frameFile(const std::filesystem::path& file, int frame) {
  std::filesystem::path p = file;
  p.replace_filename(
      fmt::format("{}.{:04d}{}", file.stem().string(), frame, file.extension().string()));
  return p;
}

}  // namespace illum

#include "semcage/io/session_file.h"

#include "semcage/io/atomic_file.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "semcage/core/error.h"

namespace semcage::io {

namespace {

std::string describe(const std::string& name, int resolution) {
  const auto type = parse_coordinate_type(name);
  if (!type) return "weights from a file";
  switch (*type) {
    case CoordinateType::Green:
      return "Green coordinates";
    case CoordinateType::Harmonic:
      return "harmonic coordinates on a grid of " + std::to_string(resolution);
    case CoordinateType::MeanValue:
      break;
  }
  return "mean value coordinates";
}

std::string recorded_coordinates(const Project& p) { return p.coordinates ? coordinate_type_name(*p.coordinates) : ""; }

}  // namespace

SessionFile capture_session(const EditSession& s, const Project& project) {
  SessionFile f;
  f.paths = project.paths;
  f.coordinates = recorded_coordinates(project);
  if (project.coordinates == CoordinateType::Harmonic) f.harmonic_resolution = project.harmonic_resolution;
  f.level = s.level();
  f.threshold = s.thresholds().global;
  for (std::size_t p = 0; p < s.thresholds().per_part.size(); ++p)
    if (s.thresholds().per_part[p]) f.part_thresholds.emplace_back(static_cast<int>(p), *s.thresholds().per_part[p]);
  f.selection = s.selection();
  f.history = s.history();
  f.position = s.history_position();
  f.view = s.view();
  return f;
}

void restore_session(EditSession& s, const Project& project, const SessionFile& f, const std::string& source) {
  if (!f.coordinates.empty()) {
    const std::string loaded = recorded_coordinates(project);
    const int resolution = project.coordinates == CoordinateType::Harmonic ? project.harmonic_resolution : 0;
    if (loaded != f.coordinates || (loaded == "harmonic" && resolution != f.harmonic_resolution)) {
      std::string hint;
      if (loaded.empty())
        hint = "open it without the weights file";
      else
        hint = "reopen with --coordinates " + f.coordinates;
      if (f.coordinates == "harmonic") hint += " --grid " + std::to_string(f.harmonic_resolution);
      throw InputError(source, "was edited with " + describe(f.coordinates, f.harmonic_resolution) +
                                   ", but the model is loaded with " + describe(loaded, resolution) + ": " + hint);
    }
  }
  try {
    s.restore_history(f.history, f.position);
  } catch (const std::invalid_argument& e) {
    throw InputError(source, std::string("does not fit the loaded inputs: ") + e.what());
  }
  auto run = [&](const std::string& text) { s.apply(parse_command(text, source), source); };
  run("level " + std::to_string(f.level));
  // Thresholds are written with full precision so the control points come back the same.
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", f.threshold);
  run(std::string("threshold ") + buf);
  for (const auto& [part, tau] : f.part_thresholds) {
    std::snprintf(buf, sizeof buf, "%.17g", tau);
    run(std::string("threshold ") + buf + " part #" + std::to_string(part));
  }
  run("discard all");
  for (const int j : f.selection) run("select point " + std::to_string(j));
  run(f.view.cage_visible ? "show cage" : "hide cage");
  run(f.view.texture_visible ? "show texture" : "hide texture");
  run(f.view.control_points_visible ? "show control points" : "hide control points");
}

LoadOptions session_load_options(const SessionFile& f, LoadOptions options) {
  if (const auto type = parse_coordinate_type(f.coordinates)) {
    options.coordinates = *type;
    if (*type == CoordinateType::Harmonic) options.harmonic_resolution = f.harmonic_resolution;
  }
  return options;
}

void adopt_session(const SessionFile& f, ProjectPaths& paths, LoadOptions& options, bool coordinates_given) {
  if (paths.mesh.empty()) paths = f.paths;
  if (!coordinates_given) options = session_load_options(f, options);
}

void write_session(const std::string& path, const SessionFile& f) {
  nlohmann::json j;
  j["semcage_session"] = 1;
  j["mesh"] = f.paths.mesh;
  j["cage"] = f.paths.cage;
  j["annotations"] = f.paths.annotations;
  j["weights"] = f.paths.weights;
  j["level"] = f.level;
  j["threshold"] = f.threshold;
  j["part_thresholds"] = f.part_thresholds;
  j["selection"] = f.selection;
  j["position"] = f.position;
  j["view"] = {{"cage", f.view.cage_visible},
               {"control_points", f.view.control_points_visible},
               {"texture", f.view.texture_visible}};
  if (!f.coordinates.empty()) j["coordinates"] = f.coordinates;
  if (f.coordinates == "harmonic") j["harmonic_resolution"] = f.harmonic_resolution;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& e : f.history) {
    std::vector<double> flat(static_cast<std::size_t>(e.cage.size()));
    for (Eigen::Index r = 0; r < e.cage.rows(); ++r)
      for (int k = 0; k < 3; ++k) flat[static_cast<std::size_t>(3 * r + k)] = e.cage(r, k);
    history.push_back({{"label", e.label}, {"cage", flat}});
  }
  j["history"] = history;
  write_file_atomically(path, [&](std::ostream& out) { out << j.dump(1) << "\n"; });
}

SessionFile read_session(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed session: ") + e.what());
  }
  SessionFile f;
  try {
    if (j.value("semcage_session", 0) != 1) throw InputError(path, "not a semcage session (version 1)");
    f.paths = {j.at("mesh").get<std::string>(), j.at("cage").get<std::string>(), j.value("annotations", std::string()),
               j.value("weights", std::string())};
    f.level = j.at("level").get<int>();
    f.threshold = j.at("threshold").get<double>();
    f.part_thresholds = j.value("part_thresholds", std::vector<std::pair<int, double>>{});
    f.selection = j.value("selection", std::vector<int>{});
    f.position = j.at("position").get<std::size_t>();
    f.view.cage_visible = j.at("view").value("cage", true);
    f.view.texture_visible = j.at("view").value("texture", true);
    f.view.control_points_visible = j.at("view").value("control_points", true);
    f.coordinates = j.value("coordinates", std::string());
    if (!f.coordinates.empty() && !parse_coordinate_type(f.coordinates))
      throw InputError(path, "unknown coordinates \"" + f.coordinates + "\" (mvc, green or harmonic)");
    if (f.coordinates == "harmonic") {
      f.harmonic_resolution = j.at("harmonic_resolution").get<int>();
      if (f.harmonic_resolution < 4 || f.harmonic_resolution > 1024)  // as the command line allows
        throw InputError(path,
                         "harmonic_resolution " + std::to_string(f.harmonic_resolution) + " out of range [4, 1024]");
    }
    for (const auto& e : j.at("history")) {
      const auto flat = e.at("cage").get<std::vector<double>>();
      if (flat.size() % 3 != 0)
        throw InputError(path, "history entry with " + std::to_string(flat.size()) + " coordinates");
      HistoryEntry h;
      h.label = e.at("label").get<std::string>();
      h.cage.resize(static_cast<Eigen::Index>(flat.size() / 3), 3);
      for (std::size_t i = 0; i < flat.size(); ++i)
        h.cage(static_cast<Eigen::Index>(i / 3), static_cast<int>(i % 3)) = flat[i];
      f.history.push_back(std::move(h));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("bad session field: ") + e.what());
  }
  return f;
}

}  // namespace semcage::io

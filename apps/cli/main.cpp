// semcage: the command-line front end. A thin shell over the core: it loads a project, runs
// commands and prints what happened.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <iostream>
#include <unistd.h>

#include "semcage/core/error.h"
#include "semcage/core/memory.h"
#include "semcage/gestures/demo_sequences.h"
#include "semcage/gestures/hand_driver.h"
#include "semcage/gestures/hand_stream.h"
#include "semcage/io/annotations_io.h"
#include "semcage/io/project.h"
#include "common/load_options.h"
#if SEMCAGE_HAVE_CAGE
#include "semcage/cage/auto_cage.h"
#include "semcage/io/mesh_io.h"
#endif

namespace {

using namespace semcage;

/// A progress bar on stderr, silent when stderr is not a terminal.
class ProgressBar {
public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), enabled_(isatty(2) != 0) {}
  ~ProgressBar() {
    if (enabled_ && drawn_) std::fprintf(stderr, "\n");
  }
  void operator()(std::int64_t done, std::int64_t total) {
    if (!enabled_ || total <= 0) return;
    const int percent = static_cast<int>(100 * done / total);
    if (percent == last_) return;
    last_ = percent;
    drawn_ = true;
    const int width = 30, filled = width * percent / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), filled, "##############################",
                 width - filled, "", percent);
    std::fflush(stderr);
  }

private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  int last_ = -1;
};

struct Inputs {
  io::ProjectPaths paths;
  io::LoadOptions load;
  /// --coordinates and --grid of every subcommand these inputs belong to (one was given when
  /// any has a result).
  std::vector<const CLI::Option*> coordinate_options;
  bool coordinates_given() const {
    return std::any_of(coordinate_options.begin(), coordinate_options.end(),
                       [](const CLI::Option* o) { return o->count() > 0; });
  }
};

void add_inputs(CLI::App* cmd, Inputs& in, bool annotations_required) {
  const auto coordinates = app::add_load_options(*cmd, in.paths, in.load, nullptr, {true, annotations_required});
  cmd->add_option("-j,--threads", in.load.threads, "worker threads (0: all cores)");
  in.coordinate_options.insert(in.coordinate_options.end(), coordinates.begin(), coordinates.end());
}

io::Project load(const Inputs& in) {
  // A weights file gives the coordinates; asking for others would be silently ignored.
  if (!in.paths.weights.empty() && in.coordinates_given())
    throw InputError(in.paths.weights,
                     "gives the weights (-w): --coordinates and --grid compute them instead; "
                     "give one or the other");
  ProgressBar bar("mean value coordinates");
  io::LoadOptions opt = in.load;
  opt.progress = [&bar](std::int64_t d, std::int64_t t) { bar(d, t); };
  return io::load_project(in.paths, opt);
}

nlohmann::json rgb(const Rgb& c) { return {c[0], c[1], c[2]}; }

nlohmann::json info_json(const io::Project& p) {
  const CageReport& r = p.cage_report;
  auto edges = [](const std::vector<Edge>& es) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : es) j.push_back({e[0], e[1]});
    return j;
  };
  const Eigen::VectorXd sums = p.weights.W.row_sums();
  const double diag = bounding_box_diagonal(p.mesh.V);
  // What the session shows at rest: W C, plus Green coordinates' face terms.
  const std::unique_ptr<EditSession> at_rest = io::make_session(p);
  const double repro = diag > 0 ? ((at_rest->deformed_vertices() - p.mesh.V).rowwise().norm().maxCoeff() / diag) : 0.0;
  return {
      {"mesh",
       {{"path", p.paths.mesh},
        {"vertices", p.mesh.num_vertices()},
        {"faces", p.mesh.num_faces()},
        {"polygons_triangulated", p.mesh_info.polygons_triangulated},
        {"bounding_box_diagonal", diag}}},
      {"cage",
       {{"path", p.paths.cage},
        {"vertices", p.cage.num_vertices()},
        {"faces", p.cage.num_faces()},
        {"closed", r.closed()},
        {"manifold", r.manifold()},
        {"consistently_oriented", r.oriented()},
        {"inside_out", r.inside_out()},
        {"boundary_edges", edges(r.boundary_edges)},
        {"nonmanifold_edges", edges(r.nonmanifold_edges)},
        {"nonmanifold_vertices", r.nonmanifold_vertices},
        {"misoriented_edges", edges(r.misoriented_edges)},
        {"degenerate_faces", r.degenerate_faces},
        {"unreferenced_vertices", r.unreferenced_vertices},
        {"ok", r.ok()}}},
      {"enclosure", {{"vertices_outside", p.enclosure.outside.size()}, {"outside", p.enclosure.outside}}},
      {"weights",
       {{"name", p.weights.coordinate_name},
        {"computed", p.weights_computed},
        {"rows", p.weights.W.rows()},
        {"cols", p.weights.W.cols()},
        {"stored", to_string(p.weights.W.storage())},
        {"kept", p.weights.W.stored()},
        {"bytes", p.weights.W.bytes()},
        {"min", p.weights.W.min_coeff()},
        {"max", p.weights.W.max_coeff()},
        {"max_row_sum_error", sums.size() ? (sums.array() - 1.0).abs().maxCoeff() : 0.0},
        {"max_reproduction_error_over_diagonal", repro},
        {"automatic_threshold", automatic_threshold(p.weights.W)}}},
      {"parts", {{"count", p.parts.parts.size()}, {"levels", p.parts.max_level() + 1}}},
      {"notes", p.notes},
  };
}

void print_info(const io::Project& p) {
  const nlohmann::json j = info_json(p);
  std::cout << "mesh   " << p.paths.mesh << ": " << p.mesh.num_vertices() << " vertices, " << p.mesh.num_faces()
            << " faces\n";
  std::cout << "cage   " << p.paths.cage << ": " << p.cage.num_vertices() << " vertices, " << p.cage.num_faces()
            << " faces; "
            << (p.cage_report.ok() ? "closed, manifold, consistently oriented, no degenerate faces"
                                   : "HAS DEFECTS (see notes)")
            << "\n";
#if SEMCAGE_HAVE_CAGE
  if (const auto crossing = self_intersections(p.cage); !crossing.empty()) {
    std::cout << "         SELF-INTERSECTING: faces";
    for (const auto& [a, b] : crossing) std::cout << " " << a << "/" << b;
    std::cout << (crossing.size() >= 10 ? " ..." : "") << " cross (a cage must not: the coordinates fold there)\n";
  } else if (p.cage_report.ok()) {
    std::cout << "         no self-intersections\n";
  }
#endif
  std::cout << "         encloses the mesh: "
            << (p.enclosure.outside.empty() ? std::string("yes, every vertex inside")
                                            : "no, " + std::to_string(p.enclosure.outside.size()) + " vertices outside")
            << "\n";
  if (!p.enclosure.outside.empty()) {
    std::cout << "         outside:";
    for (std::size_t k = 0; k < p.enclosure.outside.size() && k < 20; ++k) std::cout << " " << p.enclosure.outside[k];
    if (p.enclosure.outside.size() > 20) std::cout << " ... (--json lists all)";
    std::cout << "\n";
  }
  const auto& w = j["weights"];
  std::cout << "weights " << w["name"].get<std::string>() << (p.weights_computed ? " (computed)" : " (from file)")
            << ": " << w["rows"] << " x " << w["cols"] << " " << w["stored"].get<std::string>()
            << (p.weights.W.storage() == WeightStorage::Sparse
                    ? " (" + std::to_string(w["kept"].get<std::size_t>()) + " kept)"
                    : std::string())
            << ", " << format_bytes(static_cast<double>(w["bytes"].get<std::size_t>())) << ", range [" << w["min"]
            << ", " << w["max"] << "], max |row sum - 1| " << w["max_row_sum_error"]
            << ", rest mesh reproduced to (max / diagonal) " << w["max_reproduction_error_over_diagonal"] << "\n";
  std::cout << "parts  " << p.parts.parts.size() << " on " << p.parts.max_level() + 1 << " levels; automatic threshold "
            << w["automatic_threshold"] << "\n";
  for (const auto& n : p.notes) std::cout << "note   " << n << "\n";
}

int cmd_parts(const io::Project& p, std::optional<double> tau, std::optional<int> level, bool json) {
  const std::unique_ptr<EditSession> session = io::make_session(p);
  EditSession& s = *session;
  if (tau) s.apply(parse_command("threshold " + std::to_string(*tau)));
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < p.parts.parts.size(); ++i) {
    const Part& part = p.parts.parts[i];
    if (level && part.level != *level) continue;
    const auto cps = s.control_points_of(static_cast<int>(i));
    if (json) {
      out.push_back({{"index", i},
                     {"tag", part.tag},
                     {"path", part.path},
                     {"level", part.level},
                     {"parent", part.parent},
                     {"annotation", part.annotation},
                     {"color", rgb(part.color)},
                     {"triangles", part.triangles.size()},
                     {"vertices", part.vertices.size()},
                     {"threshold", s.thresholds().of(static_cast<int>(i))},
                     {"control_points", cps}});
      continue;
    }
    std::cout << std::string(2 * static_cast<std::size_t>(part.level), ' ') << "#" << i << " " << part.tag
              << "  (level " << part.level << ", " << part.triangles.size() << " triangles): " << cps.size()
              << " control points:";
    for (const int j : cps) std::cout << " " << j;
    std::cout << "\n";
  }
  if (json)
    std::cout << nlohmann::json{{"threshold", s.thresholds().global},
                                {"automatic_threshold", s.automatic_threshold()},
                                {"parts", out}}
                     .dump(2)
              << "\n";
  else
    std::cout << "threshold " << s.thresholds().global << " (automatic " << s.automatic_threshold() << ")\n";
  return 0;
}

/// Runs the script; returns the 1-based line that failed (the edits before it are kept), or 0.
std::size_t run_script(EditSession& s, const io::Project& p, const std::string& script_path, bool verbose) {
  try {
    io::run_script(s, p, script_path, [&](std::size_t n, const CommandResult& r) {
      if (verbose) std::cerr << script_path << ":" << n << ": " << r.message << "\n";
    });
    return 0;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    if (e.line() == 0) throw;  // the script itself could not be read
    return e.line();
  }
}

int cmd_edit(const io::Project& p, const std::string& script, const std::string& out_mesh,
             const std::string& out_annotations, const std::string& out_cage, bool verbose) {
  for (const std::string* out : {&out_mesh, &out_annotations, &out_cage})
    if (!out->empty()) io::check_not_an_input(*out, p.paths);
  const std::unique_ptr<EditSession> session = io::make_session(p);
  EditSession& s = *session;
  const std::size_t failed = run_script(s, p, script, verbose);
  // Whatever happened, the edits that did apply are written: the user's work is kept.
  if (!out_mesh.empty()) io::save_mesh(out_mesh, s, p);
  if (!out_cage.empty()) io::write_mesh(out_cage, s.deformed_cage());
  if (!out_annotations.empty()) {
    if (!p.annotations) throw InputError(out_annotations, "no annotations were loaded (-a) to write back");
    io::write_annotations(out_annotations, *p.annotations, p.mesh.num_faces());
  }
  const std::size_t edits = s.history_position();
  if (failed) {
    std::cerr << "stopped at " << script << ":" << failed << "; the " << edits << " edit(s) before it were applied"
              << (out_mesh.empty() ? "" : " and saved to " + out_mesh) << "\n";
    return 1;
  }
  std::cerr << edits << " edit(s) applied" << (out_mesh.empty() ? "" : "; wrote " + out_mesh) << "\n";
  return 0;
}

int cmd_demo(const std::string& sample_dir, const std::string& out_dir) {
  io::ProjectPaths paths{sample_dir + "/critter.off", sample_dir + "/critter_cage.off", sample_dir + "/critter.triant",
                         ""};
  for (const auto* f : {&paths.mesh, &paths.cage, &paths.annotations})
    if (!std::filesystem::exists(*f)) throw InputError(*f, "bundled sample not found (use --sample-dir)");
  Inputs in;
  in.paths = paths;
  const io::Project p = load(in);
  print_info(p);
  std::cout << "\n";
  cmd_parts(p, std::nullopt, std::nullopt, false);
  std::filesystem::create_directories(out_dir);
  const std::string script = sample_dir + "/demo.script";
  std::cout << "\nrunning " << script << "\n";
  int rc = cmd_edit(p, script, out_dir + "/critter_edited.obj", out_dir + "/critter_edited.triant",
                    out_dir + "/critter_cage_edited.obj", true);
  if (rc != 0) return rc;
  // The same edit of the textured glTF twin (the same vertices and triangles): the asset with its
  // texture, normals moved with the surface, parts in its extras.
  in.paths.mesh = sample_dir + "/critter.glb";
  if (std::filesystem::exists(in.paths.mesh)) {
    std::cout << "\nthe same edit of " << in.paths.mesh << "\n";
    rc = cmd_edit(load(in), script, out_dir + "/critter_edited.glb", "", "", false);
  }
  if (rc == 0)
    std::cout << "wrote " << out_dir
              << "/critter_edited.obj, critter_edited.glb, critter_edited.triant, critter_cage_edited.obj\n";
  return rc;
}

/// Replays a recorded hand stream: the recogniser's events, and with a model the edits they make
/// (the model placed in front of the stream's first view, the gaze hovering), written as an edit
/// script and a deformed mesh when asked.
int cmd_gestures_replay(const std::string& stream, const std::optional<io::Project>& p, const std::string& script_out,
                        const std::string& out_mesh) {
  const std::vector<gestures::TrackingFrame> frames = gestures::read_hand_stream(stream);
  std::cout << stream << ": " << frames.size() << " frames";
  if (!frames.empty()) std::cout << ", " << frames.front().t << " to " << frames.back().t << " s";
  std::cout << "\n";
  if (!p) {
    gestures::GestureRecognizer r;
    for (const auto& f : frames)
      for (const auto& e : r.update(f)) std::cout << gestures::describe(e) << "\n";
    for (const auto& e : r.stop()) std::cout << gestures::describe(e) << "\n";
    return 0;
  }
  for (const std::string* out : {&script_out, &out_mesh})
    if (!out->empty()) io::check_not_an_input(*out, p->paths);
  const std::unique_ptr<EditSession> session = io::make_session(*p);
  EditSession& s = *session;
  gestures::HandDriver driver;
  gestures::View first;
  for (const auto& f : frames)
    if (f.view.valid) {
      first = f.view;
      break;
    }
  driver.place(s, first);
  driver.pick_radius = 0.02 * bounding_box_diagonal(p->mesh.V);
  auto report = [&](double t, const gestures::HandDriver::Step& step) {
    for (const auto& r : step.results) std::cout << t << " s  " << (r.error ? "error: " : "") << r.message << "\n";
  };
  for (const auto& f : frames) report(f.t, driver.step(f, s));
  if (!frames.empty()) report(frames.back().t, driver.stop(s));
  if (!script_out.empty()) {
    std::ofstream out(script_out);
    out << "# edits made by the gestures of " << stream << "\n";
    for (std::size_t k = 1; k <= s.history_position(); ++k) out << s.history()[k].label << "\n";
    if (!out) throw InputError(script_out, "could not be written");
  }
  if (!out_mesh.empty()) io::save_mesh(out_mesh, s, *p);
  std::cerr << s.history_position() << " edit(s)" << (script_out.empty() ? "" : "; wrote " + script_out)
            << (out_mesh.empty() ? "" : "; wrote " + out_mesh) << "\n";
  return 0;
}

#if SEMCAGE_HAVE_CAGE
/// `semcage cage`: an automatic cage for a mesh, with how well it encloses and fits it.
int cmd_cage(const std::string& mesh_path, const std::string& out, const AutoCageOptions& opt) {
  const Mesh mesh = io::read_mesh(mesh_path);
  AutoCageResult r;
  try {
    r = make_cage(mesh, opt);
  } catch (const InputError& e) {
    throw InputError(mesh_path, e.detail());  // name the file, not "<mesh>"
  }
  io::write_mesh(out, r.cage);
  std::cout << "cage      " << out << ": " << r.vertices << " vertices (asked " << opt.target_vertices << "), "
            << r.cage.num_faces() << " faces; closed, manifold, outward, no self-intersections\n";
  std::cout << "encloses  " << mesh_path << ": " << (r.vertices_outside == 0 ? "yes" : "NO") << ", min winding number "
            << r.min_winding << ", " << r.vertices_outside << " of " << mesh.num_vertices() << " vertices outside\n";
  std::cout << "distance  cage to mesh: max " << r.max_distance_to_mesh << " (" << r.max_distance_relative()
            << " of the diagonal " << r.diagonal << "), mean " << r.mean_distance << " (" << r.mean_distance_relative()
            << ")\n";
  std::cout << "time      " << r.seconds << " s (alpha " << r.alpha << ", offset " << r.offset << ", " << r.attempts
            << (r.attempts == 1 ? " wrap" : " wraps") << ")\n";
  for (const auto& n : r.notes) std::cout << "note      " << n << "\n";
  return 0;
}
#endif

/// What the command line asks for: the subcommand given and its options (CLI11 binds them here,
/// so it stays where it was made).
struct CommandLine {
  Inputs in;
  bool json = false;
  CLI::App *info = nullptr, *weights = nullptr, *parts = nullptr, *edit = nullptr, *demo = nullptr;
  CLI::App *replay = nullptr, *hands_demo = nullptr;
  std::string weights_out;
  std::optional<double> sparse_epsilon;
  std::optional<double> tau;
  std::optional<int> level;
  std::string script, out_mesh, out_annotations, out_cage;
  bool verbose = false;
  std::string sample_dir = SEMCAGE_SAMPLE_DIR, out_dir = "semcage-demo";
  std::string stream;
  Inputs hand_in;
  std::string hands_script, hands_mesh;
  std::string demo_stream;
#if SEMCAGE_HAVE_CAGE
  CLI::App* cage = nullptr;
  std::string cage_mesh, cage_out;
  AutoCageOptions cage_opt;
#endif
};

// The subcommands that load a project: info, weights, parts, edit.
void add_project_commands(CLI::App& app, CommandLine& c) {
  c.info = app.add_subcommand("info", "summary of the inputs and every check: cage, enclosure, weights, parts");
  add_inputs(c.info, c.in, false);
  c.info->add_flag("--json", c.json, "machine-readable output");

  c.weights =
      app.add_subcommand("weights", "compute the coordinates (--coordinates, default mean value) and save them");
  add_inputs(c.weights, c.in, false);
  c.weights->add_option("-o,--output", c.weights_out, "output (.scw binary, or .coord text)")->required();
  c.weights
      ->add_option("--sparse", c.sparse_epsilon,
                   "drop weights with |w| below this, renormalise each row, store sparsely (.scw)")
      ->check(CLI::NonNegativeNumber);

  c.parts = app.add_subcommand("parts", "the part hierarchy with each part's control points");
  add_inputs(c.parts, c.in, false);  // a glTF may carry its parts
  c.parts->add_option("-t,--threshold", c.tau, "threshold tau (default: automatic)")->check(CLI::Range(0.0, 1.0));
  c.parts->add_option("-l,--level", c.level, "only parts at this level");
  c.parts->add_flag("--json", c.json, "machine-readable output");

  c.edit = app.add_subcommand("edit", "apply an edit script; write the deformed mesh and annotations");
  add_inputs(c.edit, c.in, false);
  c.edit->add_option("-s,--script", c.script, "edit script, one command per line")
      ->required()
      ->check(CLI::ExistingFile);
  c.edit->add_option("-o,--output", c.out_mesh, "deformed mesh (.obj, .off, .ply)")->required();
  c.edit->add_option("--annotations-out", c.out_annotations, "annotations, triangle ids unchanged");
  c.edit->add_option("--cage-out", c.out_cage, "deformed cage");
  c.edit->add_flag("-v,--verbose", c.verbose, "print what each command did");
}

// `semcage demo`, and `semcage gestures replay` / `semcage gestures demo`.
void add_demo_and_gesture_commands(CLI::App& app, CommandLine& c) {
  c.demo = app.add_subcommand("demo", "the whole pipeline on the bundled sample");
  c.demo->add_option("--sample-dir", c.sample_dir, "where the bundled sample is");
  c.demo->add_option("-o,--output-dir", c.out_dir, "where to write the results");

  auto* hands =
      app.add_subcommand("gestures", "recorded hand tracking: replay a stream's gestures, or write the demo stream");
  hands->require_subcommand(1);
  c.replay = hands->add_subcommand("replay", "the gestures of a hand stream, and with a model the edits they make");
  c.replay->add_option("stream", c.stream, "hand stream (docs/gestures.md)")->required()->check(CLI::ExistingFile);
  app::add_input_options(*c.replay, c.hand_in.paths);
  c.replay->add_option("-s,--script-out", c.hands_script, "the edits as an edit script");
  c.replay->add_option("-o,--output", c.hands_mesh, "the deformed mesh");
  c.hands_demo =
      hands->add_subcommand("demo", "write the scripted demo session (select, drag, rotate) as a hand stream");
  c.hands_demo->add_option("-o,--output", c.demo_stream, "hand stream to write")->required();
}

#if SEMCAGE_HAVE_CAGE
// `semcage cage`.
void add_cage_command(CLI::App& app, CommandLine& c) {
  c.cage = app.add_subcommand("cage", "make a coarse closed cage that encloses a mesh (alpha wrap + simplification)");
  c.cage->add_option("mesh", c.cage_mesh, "triangle mesh (.obj, .off, .ply)")->required()->check(CLI::ExistingFile);
  c.cage->add_option("-o,--output", c.cage_out, "cage to write (.obj, .off, .ply)")->required();
  c.cage->add_option("-n,--vertices", c.cage_opt.target_vertices, "vertices of the cage (30 to 1000 is useful)");
  c.cage->add_option("--alpha", c.cage_opt.alpha, "wrap alpha / bounding-box diagonal (default: from --vertices)");
  c.cage->add_option("--offset", c.cage_opt.offset, "wrap offset / diagonal (default: alpha / 4)");
  c.cage->add_option("-j,--threads", c.cage_opt.threads, "worker threads (0: all cores)");
}
#endif

/// `semcage gestures demo`: writes the scripted demo session as a hand stream.
int cmd_hands_demo(const std::string& out) {
  const auto session = gestures::demo_session();
  gestures::write_hand_stream(out, session.frames);
  std::cerr << "wrote " << out << " (" << session.frames.size() << " frames)\n";
  return 0;
}

/// `semcage gestures replay`: checks that the model is given whole, or not at all, then replays.
int cmd_replay(const CommandLine& c) {
  const io::ProjectPaths& paths = c.hand_in.paths;
  if (paths.mesh.empty() != paths.cage.empty())
    throw InputError(c.stream, "replay takes a mesh and a cage, or neither");
  if (paths.mesh.empty() &&
      !(c.hands_script.empty() && c.hands_mesh.empty() && paths.annotations.empty() && paths.weights.empty()))
    throw InputError(c.stream, "-o, -s, -a and -w need a mesh and a cage to edit (replay STREAM MESH CAGE ...)");
  std::optional<io::Project> project;
  if (!paths.mesh.empty()) project.emplace(load(c.hand_in));
  return cmd_gestures_replay(c.stream, project, c.hands_script, c.hands_mesh);
}

/// `semcage weights`: the project's weights (sparsified with --sparse) written to `out`.
int cmd_weights(const io::Project& p, const std::string& out, std::optional<double> sparse_epsilon) {
  io::WeightsData w = p.weights;
  if (sparse_epsilon) {
    SparsifyReport r;
    const MatrixX3d rest = p.weights.W.multiply(p.cage.V);
    w.W = convert_weights(p.weights.W, WeightStorage::Sparse, *sparse_epsilon, &r, &p.cage.V, &rest);
    std::cerr << "sparse    |w| >= " << r.epsilon << ": kept " << r.kept << " of " << r.total << " weights ("
              << 100.0 * r.share_kept() << " %), " << r.dense_rows << " row(s) kept whole\n"
              << "          reproduction: max |W_s C - W C| " << r.max_error << " (" << r.max_error / r.diagonal
              << " of the diagonal)\n";
    if (r.share_kept() > 2.0 / 3.0)
      std::cerr << "note      keeping more than 2/3 of the weights, sparse storage (12 bytes a weight) is larger "
                   "than dense (8); a larger --sparse helps\n";
  }
  io::check_not_an_input(out, p.paths);
  io::save_weights(out, w, p.mesh, p.cage);
  std::cerr << "wrote " << out << " (" << w.W.rows() << " x " << w.W.cols() << ", " << to_string(w.W.storage())
            << ")\n";
  return 0;
}

/// Runs the subcommand given; throws what its steps throw.
int run(const CommandLine& c) {
#if SEMCAGE_HAVE_CAGE
  if (*c.cage) return cmd_cage(c.cage_mesh, c.cage_out, c.cage_opt);
#endif
  if (*c.demo) return cmd_demo(c.sample_dir, c.out_dir);
  if (*c.hands_demo) return cmd_hands_demo(c.demo_stream);
  if (*c.replay) return cmd_replay(c);
  const io::Project p = load(c.in);
  if (*c.info) {
    if (c.json)
      std::cout << info_json(p).dump(2) << "\n";
    else
      print_info(p);
    return 0;
  }
  if (*c.weights) return cmd_weights(p, c.weights_out, c.sparse_epsilon);
  if (*c.parts) {
    if (!p.annotations)
      throw InputError(p.paths.mesh, "has no parts of its own: give the annotations (-a FILE.triant)");
    return cmd_parts(p, c.tau, c.level, c.json);
  }
  if (*c.edit) return cmd_edit(p, c.script, c.out_mesh, c.out_annotations, c.out_cage, c.verbose);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"semcage: reshape annotated 3D models by their parts through a cage"};
  app.require_subcommand(1);
  CommandLine c;
  add_project_commands(app, c);
  add_demo_and_gesture_commands(app, c);
#if SEMCAGE_HAVE_CAGE
  add_cage_command(app, c);
#endif
  CLI11_PARSE(app, argc, argv);
  try {
    return run(c);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
}

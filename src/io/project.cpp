#include "semcage/io/project.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "semcage/core/error.h"
#include "semcage/core/green_coordinates.h"
#include "semcage/core/harmonic_coordinates.h"
#include "semcage/core/memory.h"
#include "semcage/io/annotations_io.h"

namespace semcage::io {

std::string file_stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

namespace {

// The mesh and the cage, and what reading them noted; throws InputError for a cage too small to be one.
void read_mesh_and_cage(Project& p) {
  const ProjectPaths& paths = p.paths;
  p.mesh = read_mesh(paths.mesh, &p.mesh_info, &p.mesh_source);
  for (const std::string& note : p.mesh_info.notes) p.notes.push_back(note);
  if (p.mesh.num_faces() == 0)
    throw InputError(paths.mesh, "no triangles (" + std::to_string(p.mesh.num_vertices()) +
                                     " vertices, 0 faces): there is no surface to deform");
  p.cage = read_mesh(paths.cage, &p.cage_info);
  if (p.mesh_info.polygons_triangulated > 0)
    p.notes.push_back(paths.mesh + ": " + std::to_string(p.mesh_info.polygons_triangulated) +
                      " polygons were fan-triangulated (face indices after them shift)");
  if (p.cage.num_vertices() < 4 || p.cage.num_faces() < 4)
    throw InputError(paths.cage, "a cage needs at least 4 vertices and 4 faces, this one has " +
                                     std::to_string(p.cage.num_vertices()) + " and " +
                                     std::to_string(p.cage.num_faces()));
}

// The cage's defects and the mesh vertices it leaves outside, as notes (reported, not thrown).
void note_cage_checks(Project& p, unsigned threads) {
  const ProjectPaths& paths = p.paths;
  p.cage_report = check_cage(p.cage);
  for (const auto& problem : p.cage_report.problems()) p.notes.push_back(paths.cage + ": " + problem);
  p.enclosure = check_enclosure(p.mesh.V, p.cage, threads);
  if (!p.enclosure.outside.empty())
    p.notes.push_back(paths.cage + ": " + std::to_string(p.enclosure.outside.size()) + " of " +
                      std::to_string(p.mesh.num_vertices()) +
                      " mesh vertices lie outside the cage (deformation still works; they follow it less predictably)");
}

// The annotations (their triangle order detected, reversed ones put in face order) and the part
// hierarchy built from them (the whole mesh as one part without annotations).
void read_annotations_and_parts(Project& p) {
  const ProjectPaths& paths = p.paths;
  std::vector<Annotation> annotations;
  if (!paths.annotations.empty()) {
    p.annotations = read_annotations(paths.annotations);
    const TriangleOrderGuess guess = guess_triangle_order(p.annotations->annotations, p.mesh);
    if (guess.order == TriangleOrder::Reversed) {
      apply_triangle_order(p.annotations->annotations, TriangleOrder::Reversed, p.mesh.num_faces());
      p.annotations->order = TriangleOrder::Reversed;
      p.notes.push_back(paths.annotations +
                        ": triangles are numbered from the last face (older annotation tool); "
                        "detected by adjacency (" +
                        std::to_string(static_cast<int>(100 * guess.reversed_coherence)) + "% coherent reversed vs " +
                        std::to_string(static_cast<int>(100 * guess.forward_coherence)) +
                        "% as written); they are written back the same way");
    }
    annotations = p.annotations->annotations;
  } else if (p.mesh_source.parts) {
    p.annotations = p.mesh_source.parts;
    annotations = p.annotations->annotations;
    p.notes.push_back(paths.mesh + ": " + std::to_string(annotations.size()) + " parts read from the file's extras");
  }
  p.parts = build_part_hierarchy(annotations, p.mesh, file_stem(paths.mesh),
                                 paths.annotations.empty() ? paths.mesh : paths.annotations);
  for (const auto& n : p.parts.notes)
    p.notes.push_back((paths.annotations.empty() ? paths.mesh : paths.annotations) + ": " + n);
}

// The storage the weights are kept in, shared by the steps that read or compute them: the memory
// check before computing, the conversion to that storage, and the note on sparse weights.
struct WeightStore {
  WeightStore(Project& project, const LoadOptions& load_options)
      : p(project),
        options(load_options),
        storage(load_options.storage.value_or(WeightStorage::Double)),
        nv(static_cast<double>(project.mesh.num_vertices())) {}

  // Refused before computing when they would not fit: `columns` of weights in the storage asked
  // for (sparse: counted as dense, the share kept is not known before), plus `transient` bytes
  // the computation holds on the way.
  void need(Eigen::Index columns, const std::string& what, const std::string& of, double transient = 0.0) const {
    const WeightStorage counted = storage == WeightStorage::Float ? WeightStorage::Float : WeightStorage::Double;
    require_memory(weight_bytes(counted, nv, static_cast<double>(columns)) + transient,
                   what + " for " + std::to_string(p.mesh.num_vertices()) + " vertices x " + std::to_string(columns) +
                       " " + of + " (" + (counted == WeightStorage::Float ? "dense floats" : "dense doubles") +
                       (transient > 0 ? ", and the doubles they are computed in" : "") + ")",
                   p.paths.mesh);
  }
  void note_sparse(const SparsifyReport& r, double diagonal) {
    p.notes.push_back("sparse weights, |w| >= " + std::to_string(r.epsilon) + ": kept " + std::to_string(r.kept) +
                      " of " + std::to_string(r.total) + ", reproduction error " + std::to_string(r.max_error) + " (" +
                      std::to_string(diagonal > 0 ? r.max_error / diagonal : 0.0) + " of the diagonal)");
  }
  WeightMatrix store(WeightMatrix W) {
    if (W.storage() == storage && storage != WeightStorage::Sparse) return W;
    if (W.storage() == WeightStorage::Sparse && storage == WeightStorage::Sparse) return W;
    SparsifyReport r;
    const MatrixX3d rest = W.multiply(p.cage.V, options.threads);
    WeightMatrix out = convert_weights(W, storage, options.sparse_epsilon, &r, &p.cage.V, &rest);
    if (storage == WeightStorage::Sparse) note_sparse(r, r.diagonal);
    return out;
  }
  // Green's face weights: floats when floats are asked for; sparse storage keeps them dense (psi
  // is not local).
  WeightMatrix store_faces(WeightMatrix psi) const {
    const bool to_float = storage == WeightStorage::Float && !psi.empty() && psi.storage() != WeightStorage::Float;
    return to_float ? convert_weights(psi, WeightStorage::Float) : psi;
  }

  Project& p;
  const LoadOptions& options;
  const WeightStorage storage;
  const double nv;
};

// The weights file, stored as asked, with a note when its rows are not coordinates of this mesh
// in this cage.
void read_weights_file(WeightStore& ws) {
  Project& p = ws.p;
  p.weights = load_weights(p.paths.weights, p.mesh, p.cage);
  {
    // Generalized barycentric coordinates sum to 1 in every row (inside the cage): a file whose
    // rows do not is for another mesh or cage, or no coordinates at all, and would deform
    // nothing as it should. Said, not refused: the user decides.
    const MatrixX3d sums = p.weights.W.multiply(MatrixX3d::Ones(p.cage.num_vertices(), 3));
    Eigen::Index worst = 0;
    const double off = sums.col(0).array().isNaN().any() ? std::numeric_limits<double>::infinity()
                                                         : (sums.col(0).array() - 1.0).abs().maxCoeff(&worst);
    if (off > 1e-4)
      p.notes.push_back(p.paths.weights + ": rows do not sum to 1 (vertex " + std::to_string(worst) + ": " +
                        std::to_string(sums(worst, 0)) +
                        "): not coordinates of this mesh in this cage (or the "
                        "vertex lies outside it); the mesh at rest is not reproduced there");
  }
  if (ws.options.storage) p.weights.W = ws.store(std::move(p.weights.W));
  p.weights.face_weights = ws.store_faces(std::move(p.weights.face_weights));
}

// Mean value coordinates tolerate a defective cage (badly, and the notes say so); Green and
// harmonic coordinates are defined by the cage as a closed surface and mean nothing without one:
// throws InputError naming the cage and its defects.
void refuse_defective_cage(const Project& p, CoordinateType coordinates) {
  std::string what;
  for (const auto& problem : p.cage_report.problems()) what += (what.empty() ? "" : "; ") + problem;
  throw InputError(p.paths.cage, std::string(coordinates == CoordinateType::Green ? "Green" : "harmonic") +
                                     " coordinates need a closed, manifold, consistently oriented cage: " + what);
}

// Harmonic coordinates on a grid of the options' resolution, with a note on the solve.
void compute_harmonic(WeightStore& ws) {
  Project& p = ws.p;
  const LoadOptions& options = ws.options;
  const double transient = ws.storage == WeightStorage::Double
                               ? 0.0
                               : weight_bytes(WeightStorage::Double, ws.nv, double(p.cage.num_vertices()));
  ws.need(p.cage.num_vertices(), "harmonic coordinates", "cage vertices", transient);
  HarmonicOptions h;
  h.resolution = options.harmonic_resolution;
  h.threads = options.threads;
  HarmonicReport report;
  p.weights.coordinate_name = "Harmonic Coordinates";
  p.weights.W = ws.store(harmonic_coordinates(p.mesh.V, p.cage, h, &report));
  p.notes.push_back("harmonic coordinates on a " + std::to_string(report.nx) + " x " + std::to_string(report.ny) +
                    " x " + std::to_string(report.nz) + " grid: " + std::to_string(report.iterations) +
                    " solver iterations, " + std::to_string(report.solve_seconds) + " s");
  p.weights_computed = true;
  p.harmonic_resolution = options.harmonic_resolution;
}

// Green coordinates: the vertex part phi as W, the face part psi as the face weights.
void compute_green(WeightStore& ws) {
  Project& p = ws.p;
  // Computed whole in double, then stored: float converts both parts (the doubles of both are
  // held meanwhile), sparse only the vertex part (the face part stays dense double).
  const double vertex_part = double(p.cage.num_vertices()), face_part = double(p.cage.num_faces());
  const double transient = ws.storage == WeightStorage::Double ? 0.0
                           : ws.storage == WeightStorage::Float
                               ? weight_bytes(WeightStorage::Double, ws.nv, vertex_part + face_part)
                               : weight_bytes(WeightStorage::Double, ws.nv, vertex_part);
  ws.need(p.cage.num_vertices() + p.cage.num_faces(), "Green coordinates", "cage vertices and faces", transient);
  if (!p.enclosure.outside.empty())
    p.notes.push_back(p.paths.cage + ": " + std::to_string(p.enclosure.outside.size()) +
                      " mesh vertices lie outside the cage, where Green coordinates do not reproduce them "
                      "(they follow the cage only inside it)");
  GreenCoordinates g = green_coordinates(p.mesh.V, p.cage, ws.options.threads);
  p.weights.coordinate_name = "Green Coordinates";
  p.weights.W = ws.store(std::move(g.phi));
  p.weights.face_weights = ws.store_faces(std::move(g.psi));
  p.weights_computed = true;
}

// Mean value coordinates in float or sparse storage, block by block, each stored as it comes:
// the dense doubles of one block at a time.
WeightMatrix mean_value_coordinates_in_blocks(WeightStore& ws, MvcOptions& mvc) {
  Project& p = ws.p;
  const LoadOptions& options = ws.options;
  const WeightStorage storage = ws.storage;
  const Eigen::Index n = p.mesh.num_vertices(), block = 32768;
  const double transient =
      weight_bytes(WeightStorage::Double, double(std::min(n, block)), double(p.cage.num_vertices()));
  if (storage == WeightStorage::Float)
    ws.need(p.cage.num_vertices(), "mean value coordinates", "cage vertices", transient);
  else
    require_memory(transient, "mean value coordinates, " + std::to_string(block) + " vertices at a time", p.paths.mesh);
  WeightAssembler assembler(n, p.cage.num_vertices(), storage, options.sparse_epsilon);
  for (Eigen::Index b = 0; b < n; b += block) {
    const Eigen::Index m = std::min(block, n - b);
    if (options.progress) mvc.progress = [&, b](std::int64_t d, std::int64_t) { options.progress(b + d, n); };
    const Weights Wb = mean_value_coordinates(p.mesh.V.middleRows(b, m), p.cage, mvc);
    const MatrixX3d rest = storage == WeightStorage::Sparse ? MatrixX3d(Wb * p.cage.V) : MatrixX3d();
    assembler.append(Wb, &p.cage.V, storage == WeightStorage::Sparse ? &rest : nullptr);
  }
  WeightMatrix W = assembler.finish();
  if (storage == WeightStorage::Sparse) {
    ws.note_sparse(assembler.report(), bounding_box_diagonal(p.mesh.V));
  }
  return W;
}

// Mean value coordinates: whole in double, else block by block in the storage asked for.
void compute_mean_value(WeightStore& ws) {
  Project& p = ws.p;
  MvcOptions mvc;
  mvc.threads = ws.options.threads;
  p.weights.coordinate_name = "Mean Value Coordinates";
  if (ws.storage == WeightStorage::Double) {
    ws.need(p.cage.num_vertices(), "mean value coordinates", "cage vertices");
    mvc.progress = ws.options.progress;
    p.weights.W = mean_value_coordinates(p.mesh.V, p.cage, mvc);
  } else {
    p.weights.W = mean_value_coordinates_in_blocks(ws, mvc);
  }
  p.weights_computed = true;
}

// The weights: the file's when one is given, else the coordinates the options ask for.
void load_or_compute_weights(Project& p, const LoadOptions& options) {
  WeightStore ws(p, options);
  if (!p.paths.weights.empty()) {
    read_weights_file(ws);
  } else if (options.coordinates != CoordinateType::MeanValue && !p.cage_report.ok()) {
    refuse_defective_cage(p, options.coordinates);
  } else if (options.coordinates == CoordinateType::Harmonic) {
    compute_harmonic(ws);
  } else if (options.coordinates == CoordinateType::Green) {
    compute_green(ws);
  } else {
    compute_mean_value(ws);
  }
}

}  // namespace

Project load_project(const ProjectPaths& paths, const LoadOptions& options) {
  Project p;
  p.paths = paths;
  read_mesh_and_cage(p);
  note_cage_checks(p, options.threads);
  read_annotations_and_parts(p);
  load_or_compute_weights(p, options);
  if (p.weights_computed) p.coordinates = options.coordinates;
  return p;
}

std::string default_state_dir() {
  if (const char* s = std::getenv("XDG_STATE_HOME"); s && *s) return std::string(s) + "/semcage";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.local/state/semcage";
  return std::filesystem::temp_directory_path().string() + "/semcage";
}

const char* coordinate_type_name(CoordinateType type) {
  switch (type) {
    case CoordinateType::Green:
      return "green";
    case CoordinateType::Harmonic:
      return "harmonic";
    case CoordinateType::MeanValue:
      break;
  }
  return "mvc";
}

std::optional<CoordinateType> parse_coordinate_type(const std::string& name) {
  if (name == "mvc") return CoordinateType::MeanValue;
  if (name == "green") return CoordinateType::Green;
  if (name == "harmonic") return CoordinateType::Harmonic;
  return std::nullopt;
}

std::unique_ptr<EditSession> make_session(const Project& p) {
  auto s = std::make_unique<EditSession>(p.mesh, p.cage, p.weights.W, p.parts);
  if (!p.weights.face_weights.empty()) s->set_face_weights(p.weights.face_weights);  // shared, not copied
  return s;
}

void check_not_an_input(const std::string& path, const ProjectPaths& inputs, const std::string& source,
                        std::size_t line) {
  namespace fs = std::filesystem;
  const auto same = [&](const std::string& input) {
    if (input.empty()) return false;
    std::error_code ec;
    if (fs::exists(path, ec) && fs::exists(input, ec)) return fs::equivalent(path, input, ec);
    return fs::absolute(path, ec).lexically_normal() == fs::absolute(input, ec).lexically_normal();
  };
  const std::pair<const std::string*, const char*> named[] = {{&inputs.mesh, "mesh"},
                                                              {&inputs.cage, "cage"},
                                                              {&inputs.annotations, "annotations"},
                                                              {&inputs.weights, "weights"}};
  for (const auto& [input, what] : named)
    if (same(*input)) {
      const std::string detail =
          "is the project's " + std::string(what) + " (an input): writing there would replace it; choose another file";
      if (source.empty()) throw InputError(path, detail);
      throw InputError(source, line, path + " " + detail);
    }
}

void save_mesh(const std::string& path, const EditSession& session, const Project& project, SaveWhat what) {
  const MeshFormat format = mesh_format_from_path(path);
  if (what != SaveWhat::Mesh && format != MeshFormat::Gltf && format != MeshFormat::Glb)
    throw InputError(path, "a morph target or a cage node needs a glTF file (.gltf or .glb)");
  MeshWriteOptions options;
  options.parts = project.annotations ? &*project.annotations : nullptr;
  options.gltf_export = what == SaveWhat::Morph ? GltfExport::MorphTarget : GltfExport::Deformed;
  const Mesh cage = session.deformed_cage();
  if (what == SaveWhat::MeshAndCage) options.cage = &cage;
  write_mesh(path, session.deformed_mesh(), project.mesh_source, options);
}

namespace {
CommandResult save(EditSession& session, const Project& project, const Command& c, const std::string& source,
                   std::size_t line);
}  // namespace

CommandResult run_command(EditSession& session, const Project& project, const Command& c, const std::string& source,
                          std::size_t line) {
  if (c.kind != CommandKind::Save) return session.apply(c, source, line);
  check_not_an_input(c.path, project.paths, source, line);
  try {
    return save(session, project, c, source, line);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // a write that failed: named with the command's line
    throw InputError(source, line, e.what());
  }
}

namespace {
CommandResult save(EditSession& session, const Project& project, const Command& c, const std::string& source,
                   std::size_t line) {
  switch (c.save) {
    case SaveWhat::Mesh:
    case SaveWhat::Morph:
    case SaveWhat::MeshAndCage:
      save_mesh(c.path, session, project, c.save);
      return {std::string(c.save == SaveWhat::Morph         ? "saved the edit as a morph target to "
                          : c.save == SaveWhat::MeshAndCage ? "saved the deformed mesh and cage to "
                                                            : "saved the deformed mesh to ") +
                  c.path,
              false};
    case SaveWhat::Cage:
      write_mesh(c.path, session.deformed_cage());
      return {"saved the deformed cage to " + c.path, false};
    case SaveWhat::Annotations:
      if (!project.annotations) throw InputError(source, line, "no annotations were loaded, so there are none to save");
      write_annotations(c.path, *project.annotations, session.rest_mesh().num_faces());
      return {"saved the annotations to " + c.path, false};
    case SaveWhat::Weights:
      save_weights(c.path, project.weights, session.rest_mesh(), session.rest_cage());
      return {"saved the weights to " + c.path, false};
  }
  return {};
}
}  // namespace

std::size_t run_script(EditSession& session, const Project& project, const std::string& path,
                       const std::function<void(std::size_t, const CommandResult&)>& on_result) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  std::string text;
  std::size_t commands = 0;
  for (std::size_t n = 1; std::getline(in, text); ++n) {
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    const CommandResult r = run_command(session, project, parse_command(text, path, n), path, n);
    ++commands;
    if (on_result) on_result(n, r);
  }
  return commands;
}

}  // namespace semcage::io

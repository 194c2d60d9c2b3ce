#include "common/load_options.h"

namespace semcage::app {

void add_input_options(CLI::App& app, io::ProjectPaths& paths, InputRequirements required) {
  CLI::Option* mesh = app.add_option("mesh", paths.mesh, "triangle mesh (.obj, .off, .ply)")->check(CLI::ExistingFile);
  CLI::Option* cage =
      app.add_option("cage", paths.cage, "closed triangle cage (.obj, .off, .ply)")->check(CLI::ExistingFile);
  if (required.mesh_and_cage) {
    mesh->required();
    cage->required();
  }
  CLI::Option* annotations =
      app.add_option("-a,--annotations", paths.annotations, "part annotations (.triant)")->check(CLI::ExistingFile);
  if (required.annotations) annotations->required();
  app.add_option("-w,--weights", paths.weights,
                 "weights (.scw or .coord); computed when absent (mean value coordinates unless --coordinates)")
      ->check(CLI::ExistingFile);
}

std::array<const CLI::Option*, 2> add_coordinate_options(CLI::App& app, io::LoadOptions& load,
                                                         bool* coordinates_given) {
  const CLI::Option* coordinates =
      app.add_option_function<std::string>(
             "--coordinates",
             [&load, coordinates_given](const std::string& c) {
               load.coordinates = *io::parse_coordinate_type(c);
               if (coordinates_given) *coordinates_given = true;
             },
             "coordinates computed when no weights file is given: mvc (mean value), green (Green, "
             "shape-preserving) or harmonic (non-negative, local)")
          ->check(CLI::IsMember({"mvc", "green", "harmonic"}));
  const CLI::Option* grid = app.add_option("--grid", load.harmonic_resolution,
                                           "harmonic coordinates: grid cells along the cage's longest side")
                                ->check(CLI::Range(4, 1024));
  app.add_option_function<std::string>(
         "--storage", [&load](const std::string& s) { load.storage = parse_weight_storage(s); },
         "how the weights are held: double (exact), float (half the memory) or sparse (|w| >= --epsilon "
         "kept, rows renormalised); default: the weights file's own, else double")
      ->check(CLI::IsMember({"double", "float", "sparse"}));
  app.add_option("--epsilon", load.sparse_epsilon, "--storage sparse: the smallest |w| kept")
      ->check(CLI::NonNegativeNumber);
  return {coordinates, grid};
}

std::array<const CLI::Option*, 2> add_load_options(CLI::App& app, io::ProjectPaths& paths, io::LoadOptions& load,
                                                   bool* coordinates_given, InputRequirements required) {
  add_input_options(app, paths, required);
  return add_coordinate_options(app, load, coordinates_given);
}

void add_session_option(CLI::App& app, std::string& session) {
  app.add_option("--session", session,
                 "reopen a saved session (.semcage, as the editor and -o write them): its inputs unless given, its "
                 "coordinates and edits")
      ->check(CLI::ExistingFile);
}

}  // namespace semcage::app

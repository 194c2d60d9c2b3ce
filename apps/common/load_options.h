#pragma once
// The command-line options that load a project, declared once for every front end (semcage,
// semcage-editor, semcage-vr): the input files, how the weights are computed and held, and a
// saved session to reopen. One name, one check and one help text per option.

#include <CLI/CLI.hpp>

#include <array>
#include <string>

#include "semcage/io/project.h"

namespace semcage::app {

/// Which inputs a command line insists on.
struct InputRequirements {
  bool mesh_and_cage = false;  ///< the two positionals must be given (semcage's subcommands)
  bool annotations = false;    ///< -a must be given (`semcage parts`)
};

/// The input files, each checked to exist: the mesh and the cage (positional, in that order),
/// -a,--annotations and -w,--weights.
void add_input_options(CLI::App& app, io::ProjectPaths& paths, InputRequirements required = {});

/// How the weights are computed when no file gives them and how they are held, into `load`:
/// --coordinates, --grid, --storage, --epsilon. `coordinates_given`, when not null, is set when
/// --coordinates is given (a reopened session's own coordinates then yield to it). Returns the
/// --coordinates and --grid options, for a front end that refuses them beside a weights file.
std::array<const CLI::Option*, 2> add_coordinate_options(CLI::App& app, io::LoadOptions& load, bool* coordinates_given);

/// add_input_options, then add_coordinate_options.
std::array<const CLI::Option*, 2> add_load_options(CLI::App& app, io::ProjectPaths& paths, io::LoadOptions& load,
                                                   bool* coordinates_given, InputRequirements required = {});

/// --session: a saved session (.semcage) to reopen, checked to exist.
void add_session_option(CLI::App& app, std::string& session);

}  // namespace semcage::app

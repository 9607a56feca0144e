// `shellsmooth smooth --geometry G --mesh M -o OUT [options]` (docs/cli.md): global and/or local
// smoothing, in-process (default) or on a server (--server HOST:PORT), live progress, the
// smoothed mesh in the format of OUT's extension and an optional JSON report and HTML page.
#pragma once

#include <string>

#include "CLI/CLI.hpp"
#include "client/smooth_flags.h"

namespace shellsmooth::cli {

struct SmoothCommandOptions {
  std::string geometry, mesh, output, report;
  std::string report_html;  // --report-html: the report as a self-contained HTML page
  SmoothFlags smoothing;    // the flags shared with `batch` (client/smooth_flags.h)
  bool require_target = false;
  // Analysis decks (client/smooth_deck.h) and any mesh: nodes held fixed.
  std::string fix_nodes;              // --fix-nodes FILE: node ids
  std::string fix_set;                // --fix-set NAME[,NAME...]: named sets held (named_sets.h)
  std::string select;                 // --select pid=ID,... | elements=FILE | set=NAME,...
  bool move_connected_nodes = false;  // --move-connected-nodes: connection nodes may move
  double facet_deflection = 0.0;      // --facet-deflection: CAD geometry (0 = core/cad default)
  std::string server, token_file, ca_cert, client_cert, client_key;
  bool quiet = false;
};

void AddSmoothCommand(CLI::App& app, int* exit_code);
int RunSmooth(const SmoothCommandOptions& options);

}  // namespace shellsmooth::cli

// INTERIM (until the Controller registry and PaperController exist on main): the quadforce
// command line linked from the installed package, with no controller of its own. It tests the
// mechanics of the package (find_package, link, run). main.cpp.final is the real example; it
// replaces this file once quadforce/sim/paper_controller_params.hpp exists.
#include "quadforce/cli/cli.hpp"

int main(int argc, char** argv) { return quadforce::cli::run(argc, argv); }

// The quadforce executable: the command line of cli.hpp with the built-in controllers only.
#include "quadforce/cli/cli.hpp"

int main(int argc, char** argv) { return quadforce::cli::run(argc, argv); }

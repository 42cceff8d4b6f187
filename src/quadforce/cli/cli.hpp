// The quadforce command line as a function, so that a program of its own can be the quadforce
// command with more controllers in it.
//
// A program that registers its own controllers (quadforce::register_controller,
// kinds/controller_registry.hpp) calls run() from its main() after registering them:
//
//   int main(int argc, char** argv) {
//     quadforce::register_controller("my_kind", "one line for `schema`", make_my_controller);
//     return quadforce::cli::run(argc, argv);
//   }
//
// Then `run`, `sweep`, `bench` and `validate` accept `--set controller.kind=my_kind` (or
// `controller: {kind: my_kind}` in a scenario file): run() consults
// quadforce::controller_registry() when it builds each episode's controller. A kind registered
// with a parameter table has its keys controller.params.NAME in every subcommand (`--set`,
// `sweep --param`, `tune --param`) and listed by `schema`. The installed package's example,
// examples/feedforward_controller/, is such a program.
#pragma once

namespace quadforce::cli {

/// Runs the quadforce command line on argv[1..argc-1] (argv[0] is the program's name, shown in
/// help), exactly as the quadforce executable does: prints to stdout and stderr, writes the
/// files the subcommand writes, and returns the process exit status (0 on success, 1 after an
/// error it printed as "quadforce: error: ...", the parser's status for bad arguments, or
/// 128 + the signal for a sweep interrupted by SIGINT or SIGTERM).
int run(int argc, char** argv);

}  // namespace quadforce::cli

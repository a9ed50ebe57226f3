// The csro command line: parses argv, runs one subcommand, and turns every error into one line
// on stderr and an exit code (2 = bad input or usage, 1 = runtime failure).
#pragma once

namespace csro::app {

int main(int argc, char** argv);

}  // namespace csro::app

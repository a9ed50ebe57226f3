#include "engine/app/cli.hpp"

int main(int argc, char** argv) {
  return csro::app::main(argc, argv);
}

// slict_data: inspect recorded datasets (see data_commands.hpp / --help).
#include <iostream>
#include <string>
#include <vector>

#include "data_commands.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return slict::data::run_slict_data(args, std::cout, std::cerr);
}

// Entry point of the marvel firmware executable.
#include <iostream>

#include "firmware_cli.hpp"

int main(int argc, char** argv) { return marvel::firmware::run(argc, argv, std::cout, std::cerr); }

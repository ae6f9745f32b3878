// The files planscope-bench writes for its peers: numbers separated by spaces, one row a line.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

inline std::vector<std::vector<double>> rows(const std::string& path) {
  std::vector<std::vector<double>> out;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::vector<double> v;
    double x;
    while (s >> x) v.push_back(x);
    if (!v.empty()) out.push_back(v);
  }
  return out;
}

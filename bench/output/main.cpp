// bench_output [--repeats N]   (default 7)
// Cost of writing the covariance outputs: a table shaped like one error_budget/<source>.csv of
// the shipped 3 h Ottawa run (10,801 epochs x (t + 16 states), column-major σ as the analysis
// holds it, values log-uniform over 1e-14..1e2 with a few exact zeros, t in whole seconds).
// Prints the medians over the repeats of: ns per number of format_general(v, 9) and, for
// reference, of std::to_chars(general, 9); CsvWriter writing the table the way write_sigma_csv
// does (row(t, σ.row(r).transpose())) into /dev/null, as ns per number and MB/s of CSV text.
// CPU time of this (single-threaded) process, so a loaded machine moves it little.
#include "../common/bench_machine.hpp"

#include <pntfuse/runtime/decimal.hpp>
#include <pntfuse/runtime/output.hpp>

#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace pntfuse;

namespace {

constexpr Eigen::Index kEpochs = 10801;
constexpr Eigen::Index kStates = 16;
constexpr int kPrecision = 9;

struct Table {
  std::vector<double> t_s;
  Eigen::MatrixXd sigma;  // kEpochs x kStates
  std::vector<double> all;  // every number of the table, row by row (t first)
};

Table make_table() {
  Table table;
  table.sigma.resize(kEpochs, kStates);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> log10_value(-14.0, 2.0);
  std::uniform_int_distribution<int> one_in(0, 999);
  for (Eigen::Index r = 0; r < kEpochs; ++r) {
    table.t_s.push_back(static_cast<double>(r));
    table.all.push_back(table.t_s.back());
    for (Eigen::Index j = 0; j < kStates; ++j) {
      table.sigma(r, j) = one_in(rng) == 0 ? 0.0 : std::pow(10.0, log10_value(rng));
      table.all.push_back(table.sigma(r, j));
    }
  }
  return table;
}

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

template <class F>
double cpu_seconds(F&& f) {
  const double c0 = cpu_now();
  f();
  return cpu_now() - c0;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::printf("usage: bench_output [--repeats N]   (default 7)\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  std::printf("machine: %s, nproc %ld, load average %s\n", bench::cpu_model().c_str(),
              bench::available_processors(), bench::load_average().c_str());
  const Table table = make_table();
  const double numbers = static_cast<double>(table.all.size());
  std::printf("table: %ld rows x %ld columns, precision %d, %d repeats (median CPU time)\n",
              static_cast<long>(kEpochs), static_cast<long>(kStates + 1), kPrecision, repeats);

  // Each repeat formats the table 10 times: about 2 M numbers, well above the clock's grain.
  constexpr int kPasses = 10;
  std::size_t chars = 0;  // the output's length, printed so the loops cannot be dropped
  std::vector<double> fast, reference, csv;
  for (int r = 0; r < repeats; ++r) {
    char buf[40];
    fast.push_back(cpu_seconds([&] {
      for (int pass = 0; pass < kPasses; ++pass)
        for (double v : table.all) chars += static_cast<std::size_t>(runtime::format_general(v, kPrecision, buf) - buf);
    }));
    reference.push_back(cpu_seconds([&] {
      for (int pass = 0; pass < kPasses; ++pass)
        for (double v : table.all)
          chars += static_cast<std::size_t>(
              std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, kPrecision).ptr - buf);
    }));
    std::ofstream sink("/dev/null", std::ios::binary);
    std::vector<std::string> header{"t"};
    for (Eigen::Index j = 0; j < kStates; ++j) header.push_back("block.state_" + std::to_string(j));
    csv.push_back(cpu_seconds([&] {
      for (int pass = 0; pass < kPasses; ++pass) {
        runtime::CsvWriter writer(sink, header);
        for (Eigen::Index row = 0; row < kEpochs; ++row)
          writer.row(table.t_s[static_cast<std::size_t>(row)], table.sigma.row(row).transpose());
      }
      sink.flush();
    }));
  }
  std::string text;  // one pass's rows, for the size of the CSV text
  char buf[40];
  for (std::size_t i = 0; i < table.all.size(); ++i) {
    text.append(buf, runtime::format_general(table.all[i], kPrecision, buf));
    text += (i + 1) % (kStates + 1) ? ',' : '\n';
  }
  const double per_number_ns = 1e9 / (kPasses * numbers);
  const double csv_s = bench::median(csv);
  std::printf("format_general(v, %d):             %6.1f ns per number\n", kPrecision,
              bench::median(fast) * per_number_ns);
  std::printf("std::to_chars(general, %d):        %6.1f ns per number\n", kPrecision,
              bench::median(reference) * per_number_ns);
  std::printf("CsvWriter, row(t, sigma.row(r)):   %6.1f ns per number, %6.1f MB/s (%.2f MB per table)\n",
              csv_s * per_number_ns, kPasses * static_cast<double>(text.size()) / csv_s / 1e6,
              static_cast<double>(text.size()) / 1e6);
  std::printf("(checksum %zu)\nload average at the end: %s\n", chars, bench::load_average().c_str());
  return 0;
}

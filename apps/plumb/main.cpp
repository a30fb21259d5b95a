// plumb: calibrate inertial sensors without a turntable. A thin layer over the library:
// parse flags, call plumb::, print. Exit codes: see errors.hpp and the README.

#include <malloc.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "commands.hpp"
#include "common.hpp"
#include "errors.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "report_output.hpp"

namespace {

// A command runs for tens of milliseconds to minutes and then exits: memory it frees is best
// kept for its next allocation rather than handed back to the kernel and faulted in again.
// Each fresh 4 KiB page costs a fault, about 10 us in a virtual machine, and a calibration
// touched some 2 700 of them (a quarter of its CPU time). So: one arena for every thread,
// blocks under 64 MiB from the heap (larger ones, hours of samples, still mapped apart), no
// trimming under 256 MiB, the heap grown 16 MiB at a time, and its first 32 MiB in huge pages
// where the kernel offers them on request (transparent_hugepage=madvise): one fault per 2 MiB.
// Pages are still only taken when touched. On XSens's calibration 2 700 faults became 800 and
// the CPU time fell from 91 to 74 ms; `apply` and `noise` gain 5 %, their memory as flat as
// before (README, Benchmarks).
void tune_allocator() {
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
  constexpr std::size_t kHeap = 32u << 20, kHuge = 2u << 20;
  void* p = std::malloc(kHeap);
  if (p == nullptr) return;
  const auto first = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  madvise(reinterpret_cast<void*>(first), kHeap - kHuge, MADV_HUGEPAGE);  // advice: may fail
  std::free(p);
}

}  // namespace

int main(int argc, char** argv) {
  tune_allocator();
  CLI::App app{"plumb: calibrate accelerometers, gyroscopes and magnetometers without a turntable"};
  app.set_version_flag("--version", std::string("plumb ") + PLUMB_VERSION);
  app.require_subcommand(1);
  plumb::cli::add_calibrate(app);
  plumb::cli::add_apply(app);
  plumb::cli::add_compare(app);
  plumb::cli::add_inspect(app);
  plumb::cli::add_export(app);
  plumb::cli::add_simulate(app);
  plumb::cli::add_record(app);
  plumb::cli::add_noise(app);
  plumb::cli::add_simulate_still(app);
  plumb::cli::add_plan(app);
  plumb::cli::add_track(app);
  plumb::cli::guard_output_flags(app);
  plumb::cli::remember_command_line(argc, argv);
  // An interrupted command leaves none of its temporary files behind.
  plumb::io::remove_temporary_files_on_signals();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "plumb: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kUsage);
  } catch (const plumb::Error& e) {
    std::fprintf(stderr, "plumb: %s\n", plumb::cli::message_of(e).c_str());
    return static_cast<int>(plumb::cli::exit_code_of(e));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plumb: internal error: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kInternal);
  }
  return 0;
}

# The static archives plumb's own executables link in place of the shared libraries behind
# Ceres and the bag readers (README, "Fuzzing, sanitizers and linking").
#
# Loading the 31 shared objects of that chain (SuiteSparse, ATLAS, LAPACK, glog, gflags, the
# decompressors, ...) cost a calibration's process about 5 ms of its 43 (the dynamic loader's
# page faults and symbol binding). Debian ships an archive of each, built position-
# independent, except METIS and GCC's runtimes (libgfortran, libgomp), which stay shared.
#
# Sets PLUMB_STATIC_LINK_LIBRARIES to what replaces Ceres::ceres, yaml-cpp and the bag
# libraries for a target whose PLUMB_STATIC_DEPS property is on, or to nothing (the shared
# libraries for every target) when PLUMB_STATIC_DEPS is off or an archive is missing. The
# Python module never takes it: a second, static copy of glog and gflags in a process that
# loads another would clash over their global flags.

option(PLUMB_STATIC_DEPS
  "Link plumb's executables with the static archives of Ceres's and the bag readers' dependencies"
  ON)

set(PLUMB_STATIC_LINK_LIBRARIES "")

# The archives, in link order: each after the archives that call it.
set(_plumb_archives
  glog gflags
  cholmod ccolamd camd colamd amd suitesparseconfig cxsparse
  lapack f77blas blas atlas
  yaml-cpp sqlite3 bz2 z zstd lz4)
# What those archives call that is installed only shared, by their runtimes' names: the
# development links (libmetis-dev's libmetis.so, gfortran's libgfortran.so) come with packages
# the README's commands do not install. Then the system's own, by -l.
set(_plumb_shared_runtimes libmetis.so.5 libgfortran.so.5 libgomp.so.1 libunwind.so.8)
set(_plumb_system_libs Threads::Threads ${CMAKE_DL_LIBS} rt m)

# A program that calls into Ceres (a solve: every linear solver's dependency) and into each of
# the other libraries, linked with the archives: the list is used only if this links (a Ceres
# built with other dependencies than Debian's gets the shared libraries, not a failed link).
set(_plumb_static_probe [=[
#include <bzlib.h>
#include <ceres/ceres.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zlib.h>
#include <zstd.h>
struct Residual {
  template <class T> bool operator()(const T* x, T* r) const { r[0] = x[0] - T(1); return true; }
};
int main() {
  double x = 0;
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 1, 1>(new Residual),
                           nullptr, &x);
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const bool all = YAML::Load("1").as<int>() == 1 && sqlite3_libversion_number() > 0 &&
                   BZ2_bzlibVersion() != nullptr && zlibVersion() != nullptr &&
                   ZSTD_versionNumber() > 0 && LZ4F_getVersion() > 0;
  return all ? 0 : 1;
}
]=])

function(_plumb_find_static_deps)
  get_target_property(ceres_archive Ceres::ceres IMPORTED_LOCATION_RELEASE)
  if(NOT ceres_archive)
    get_target_property(ceres_archive Ceres::ceres IMPORTED_LOCATION_NOCONFIG)
  endif()
  if(NOT ceres_archive MATCHES "\\.a$")
    message(STATUS "plumb: Ceres is not a static archive here; linking its shared dependencies")
    return()
  endif()
  # Beside Ceres's own archive first: the libraries it was built with.
  get_filename_component(ceres_dir "${ceres_archive}" DIRECTORY)
  set(paths "${ceres_archive}")
  set(files ${_plumb_archives})
  list(TRANSFORM files PREPEND lib)
  list(TRANSFORM files APPEND .a)
  foreach(file IN LISTS files _plumb_shared_runtimes)
    find_library(found NAMES ${file} HINTS "${ceres_dir}" NO_CACHE)
    if(NOT found)
      message(STATUS "plumb: no ${file}; linking the shared libraries")
      return()
    endif()
    list(APPEND paths "${found}")
    unset(found)
  endforeach()
  set(libraries ${paths} ${_plumb_system_libs})
  if(NOT DEFINED PLUMB_STATIC_DEPS_LINK OR NOT PLUMB_STATIC_DEPS_LINK_FOR STREQUAL "${libraries}")
    set(dir "${CMAKE_BINARY_DIR}/CMakeFiles/plumb_static_deps")
    file(WRITE "${dir}/probe.cpp" "${_plumb_static_probe}")
    try_compile(links "${dir}/build" SOURCES "${dir}/probe.cpp"
      LINK_LIBRARIES ${libraries} Eigen3::Eigen
      CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${PLUMB_ZSTD_INCLUDE_DIR};${PLUMB_LZ4_INCLUDE_DIR}"
      CXX_STANDARD 17
      OUTPUT_VARIABLE output)
    set(PLUMB_STATIC_DEPS_LINK ${links} CACHE INTERNAL "the static archives link a Ceres program")
    set(PLUMB_STATIC_DEPS_LINK_FOR "${libraries}" CACHE INTERNAL "what that was checked for")
    if(NOT links)
      file(WRITE "${dir}/link.log" "${output}")
    endif()
  endif()
  if(NOT PLUMB_STATIC_DEPS_LINK)
    message(STATUS "plumb: the static archives do not link a Ceres program "
      "(CMakeFiles/plumb_static_deps/link.log); linking the shared libraries")
    return()
  endif()
  set(PLUMB_STATIC_LINK_LIBRARIES ${libraries} PARENT_SCOPE)
endfunction()

if(PLUMB_STATIC_DEPS)
  _plumb_find_static_deps()
endif()

# Links `target` (an executable) with the archives when they were found.
function(plumb_link_static_deps target)
  set_property(TARGET ${target} PROPERTY PLUMB_STATIC_DEPS ON)
endfunction()

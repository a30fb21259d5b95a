#pragma once
/// @file
/// A log written as an ArduPilot DataFlash file (`.BIN`), for simulations and round-trip
/// tests: FMT messages first, then UNIT, MULT and FMTU (the units ArduPilot states), PARM,
/// and the samples in time order, as ArduPilot lays them out (AP_Logger's LogStructure.h):
///
///     IMU   TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz   QBffffffIIfBBHH
///     ACC   TimeUS,I,SampleUS,AccX,AccY,AccZ                              QBQfff
///     GYR   TimeUS,I,SampleUS,GyrX,GyrY,GyrZ                              QBQfff
///     MAG   TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S   QBhhhhhhhhhBI
///     PARM  TimeUS,Name,Value,Default                                     QNff
///
/// and, with `legacy`, as older logs did: TimeMS (uint32 milliseconds) for TimeUS, the
/// instance in the name (IMU2, MAG2, ACC1) instead of the `I` field, no FMTU. Readings are
/// float32 in m/s² and rad/s, the magnetometer int16 milligauss, the temperature float32 degC.

#include <cstdint>
#include <map>
#include <string>

#include "plumb/io/imu_log.hpp"

namespace plumb::sim {

struct DataflashWriteOptions {
  std::uint64_t start_us = 1000000;  ///< boot clock of the first sample [us]
  int instance = 0;                  ///< the IMU and MAG instance written (0..2)
  bool batch = false;                ///< ACC and GYR messages instead of IMU (no temperature)
  bool legacy = false;               ///< TimeMS, numbered names, no units (older logs)
  std::map<std::string, double> parameters;  ///< PARM messages, written before the samples
};

/// True for a path ending in `.bin` or `.BIN`, the name ArduPilot gives its logs.
bool is_dataflash_name(const std::string& path);

/// The file's bytes. Throws InputError naming `log.source` when a sensor's units cannot be
/// converted to ArduPilot's (counts, arbitrary magnetometer units) or a magnetometer reading
/// leaves int16 milligauss.
std::string dataflash_bytes(const io::ImuLog& log, const DataflashWriteOptions& options = {});

/// Writes dataflash_bytes() to `path` atomically.
void write_log_dataflash(const io::ImuLog& log, const std::string& path,
                         const DataflashWriteOptions& options = {});

}  // namespace plumb::sim

#pragma once
/// @file
/// Parameter files the autopilots' ground stations load: PX4's `.params` (QGroundControl:
/// Parameters → Tools → Load from file) and ArduPilot's `.param` (Mission Planner's "Load from
/// file", MAVProxy's `param load`).
///
/// PX4's file is tab-separated, one parameter per line,
///
///     1	1	CAL_ACC0_XOFF	0.0123	9
///
/// vehicle id, component id, name, value and MAVLink type (9: REAL32, 6: INT32), after `#`
/// comment lines. ArduPilot's is `NAME,VALUE` per line, `#` comments. Both autopilots hold
/// parameters as 32-bit floats (or integers), so a value is written as the shortest decimal
/// that reads back to the same float: nothing is lost in the file that the autopilot keeps.

#include <string>
#include <vector>

namespace plumb::formats {

/// One parameter as the autopilot names it, in its units.
struct AutopilotParam {
  std::string name;      ///< e.g. "CAL_ACC0_XOFF", "INS_ACCOFFS_X"
  double value = 0.0;    ///< in the parameter's own units
  bool integer = false;  ///< an INT32 parameter (ids, enables), written without a fraction
};

/// PX4 `.params` text: `header` lines (each written after "# "), then the parameters in order.
std::string px4_params_text(const std::vector<AutopilotParam>& params,
                            const std::vector<std::string>& header, int vehicle_id = 1,
                            int component_id = 1);

/// ArduPilot `.param` text: `header` lines (each after "# "), then `NAME,VALUE` in order.
std::string ardupilot_param_text(const std::vector<AutopilotParam>& params,
                                 const std::vector<std::string>& header);

/// The value as either file writes it: an integer's decimal, or the shortest decimal that reads
/// back to the same 32-bit float. Throws std::invalid_argument for a value that is not finite,
/// does not fit a float, or (integer) is not a whole number in the INT32 range.
std::string autopilot_value_text(const AutopilotParam& p);

/// Both files' names: letters, digits and '_', at most 16 characters (MAVLink's limit).
bool valid_autopilot_param_name(const std::string& name);

}  // namespace plumb::formats

// The real rig's tip measurement, apart from the rig that commands the
// pressures: hw/stereo_tracker.h's cameras are one (OpenCameraTipSensor).
#pragma once

#include "core/types.h"

namespace softik {

// Measures the tip, mm in DATA.md's frame; throws a runtime Error if it cannot.
class TipSensor {
 public:
  virtual ~TipSensor() = default;
  virtual Vec3 MeasureTipMm() = 0;
  // Rest length stored with the cameras' calibration, mm; 0 if unknown.
  virtual double length_at_rest_mm() const { return 0.0; }
};

}  // namespace softik

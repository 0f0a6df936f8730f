#include "hw/rig.h"

#include "core/csv.h"
#include "core/error.h"

namespace softik {

void Rig::SetPressures(const Vec3& p_kpa) {
  if (!limits().Contains(p_kpa)) {
    throw InputError("refused to command pressures (" + FormatDouble(p_kpa[0]) + ", " +
                     FormatDouble(p_kpa[1]) + ", " + FormatDouble(p_kpa[2]) +
                     ") kPa: outside the rig's limits " + limits().ToString());
  }
  DoSetPressures(p_kpa);
}

}  // namespace softik

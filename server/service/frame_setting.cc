#include "server/service/frame_setting.h"

#include "absl/strings/str_cat.h"

namespace smoke::service {

std::string FrameSetting::Key() const {
  std::string key = absl::StrCat("p", period_ticks, grid ? ",g" : "", particles ? ",pt" : "",
                                 metrics ? ",m" : "");
  if (grid) {
    absl::StrAppend(&key, ",lod", lod);
    if (roi_m.has_value()) {
      absl::StrAppend(&key, ",roi", roi_m->min_m[0], ":", roi_m->min_m[1], ":", roi_m->min_m[2],
                      ":", roi_m->max_m[0], ":", roi_m->max_m[1], ":", roi_m->max_m[2]);
    }
  }
  if (particles) {
    absl::StrAppend(&key, ",b", particle_budget, ",heat", heat_bits);
    if (max_position_error_m > 0.0) {
      absl::StrAppend(&key, ",err", max_position_error_m);  // shortest round-trip digits
    } else {
      absl::StrAppend(&key, ",bits", position_bits);
    }
  }
  return key;
}

}  // namespace smoke::service

#include "dynamic_fusion_slam/core/eval/report.h"

#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

namespace {

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string jnum(double v) { return std::isfinite(v) ? formatRoundTrip(v) : "null"; }

std::string jstr(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void line(std::ostringstream& o, const std::string& label, const std::string& value) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-34s %s\n", label.c_str(), value.c_str());
  o << buf;
}

std::string stats(const ErrorStats& s) {
  std::ostringstream o;
  o << "{\"count\": " << s.count << ", \"rmse\": " << jnum(s.rmse) << ", \"mean\": " << jnum(s.mean)
    << ", \"median\": " << jnum(s.median) << ", \"min\": " << jnum(s.min)
    << ", \"max\": " << jnum(s.max) << ", \"std\": " << jnum(s.std) << "}";
  return o.str();
}

}  // namespace

std::string formatReportTable(const EvaluationReport& r) {
  std::ostringstream o;
  if (!r.ok) {
    o << "evaluation failed: " << r.error << "\n";
    return o.str();
  }
  line(o, "poses (gt / est / matched)", std::to_string(r.gt_poses) + " / " +
                                            std::to_string(r.est_poses) + " / " +
                                            std::to_string(r.matched));
  line(o, "alignment", std::string(alignmentModeName(r.alignment_mode)) +
                           (r.alignment_mode == AlignmentMode::Sim3
                                ? " (scale " + fixed(r.alignment.scale, 6) + ")"
                                : ""));
  const ErrorStats& t = r.ate.translation;
  line(o, "ATE RMSE [m]", fixed(t.rmse, 6));
  line(o, "ATE mean / median / max [m]",
       fixed(t.mean, 6) + " / " + fixed(t.median, 6) + " / " + fixed(t.max, 6));
  line(o, "ATE std [m]", fixed(t.std, 6));
  line(o, "ATE rotation RMSE / max [deg]",
       fixed(r.ate.rotation_deg.rmse, 4) + " / " + fixed(r.ate.rotation_deg.max, 4));
  if (r.rpe.ok) {
    for (const RpeSegment& s : r.rpe.segments) {
      line(o, "RPE @" + fixed(s.length, 2) + " m (" + std::to_string(s.pairs) + " pairs)",
           fixed(s.translation_m.mean, 4) + " m, " + fixed(s.translation_pct.mean, 3) + " %, " +
               fixed(s.rotation_deg_per_m.mean, 4) + " deg/m");
    }
    line(o, "RPE mean [% / deg/m]", fixed(r.rpe.mean_translation_pct, 3) + " / " +
                                        fixed(r.rpe.mean_rotation_deg_per_m, 4));
  } else {
    line(o, "RPE", "n/a");
  }
  line(o, "tracking rate", r.tracking.ok ? fixed(r.tracking.rate, 4) + " (lost " +
                                               fixed(r.tracking.lost_time, 3) + " s of " +
                                               fixed(r.tracking.span, 3) + " s)"
                                         : "n/a");
  line(o, "ground-truth path length [m]", fixed(r.path_length, 3));
  for (std::size_t i = 0; i < r.faults.size(); ++i) {
    const FaultReport& f = r.faults[i];
    line(o, "fault " + std::to_string(i + 1) + " [" + fixed(f.window.t0, 3) + ", " +
                fixed(f.window.t1, 3) + "] recovery",
         f.recovery.ok ? std::to_string(f.recovery.recovery_frames) + " frames (tracking " +
                             fixed(f.tracking_within.rate, 3) + ")"
                       : "n/a");
  }
  line(o, "ICI", r.has_ici && r.ici.ok
                     ? fixed(r.ici.ici, 4) + " (" + std::to_string(r.ici.consistent) + "/" +
                           std::to_string(r.ici.evaluated) + ", mean NEES " +
                           fixed(r.ici.mean_nees, 3) + ")"
                     : "n/a");
  line(o, "ATI", fixed(r.ati, 4));
  line(o, "FTS", fixed(r.fts, 4));
  for (const std::string& w : r.warnings) o << "warning: " << w << "\n";
  return o.str();
}

std::string reportToJson(const EvaluationReport& r) {
  std::ostringstream o;
  o << "{\n  \"ok\": " << (r.ok ? "true" : "false") << ",\n  \"error\": " << jstr(r.error) << ",\n";
  o << "  \"gt_poses\": " << r.gt_poses << ",\n  \"est_poses\": " << r.est_poses
    << ",\n  \"matched\": " << r.matched << ",\n  \"unmatched\": " << r.unmatched << ",\n";
  o << "  \"alignment\": {\"mode\": " << jstr(alignmentModeName(r.alignment_mode))
    << ", \"scale\": " << jnum(r.alignment.scale) << ", \"degenerate\": "
    << (r.alignment.degenerate ? "true" : "false") << "},\n";
  o << "  \"ate_m\": " << stats(r.ate.translation) << ",\n";
  o << "  \"ate_rot_deg\": " << stats(r.ate.rotation_deg) << ",\n";
  o << "  \"rpe\": {\"ok\": " << (r.rpe.ok ? "true" : "false")
    << ", \"mean_pct\": " << jnum(r.rpe.ok ? r.rpe.mean_translation_pct : NAN)
    << ", \"mean_deg_per_m\": " << jnum(r.rpe.ok ? r.rpe.mean_rotation_deg_per_m : NAN)
    << ", \"segments\": [";
  for (std::size_t i = 0; i < r.rpe.segments.size(); ++i) {
    const RpeSegment& s = r.rpe.segments[i];
    o << (i ? ", " : "") << "{\"length_m\": " << jnum(s.length) << ", \"pairs\": " << s.pairs
      << ", \"trans_m\": " << stats(s.translation_m) << ", \"trans_pct\": "
      << stats(s.translation_pct) << ", \"rot_deg\": " << stats(s.rotation_deg)
      << ", \"rot_deg_per_m\": " << stats(s.rotation_deg_per_m) << "}";
  }
  o << "]},\n";
  o << "  \"tracking\": {\"ok\": " << (r.tracking.ok ? "true" : "false")
    << ", \"rate\": " << jnum(r.tracking.rate) << ", \"span_s\": " << jnum(r.tracking.span)
    << ", \"lost_s\": " << jnum(r.tracking.lost_time) << ", \"lost_gaps\": " << r.tracking.lost_gaps
    << "},\n";
  o << "  \"path_length_m\": " << jnum(r.path_length) << ",\n";
  o << "  \"frame_period_s\": " << jnum(r.frame_period) << ",\n";
  o << "  \"faults\": [";
  for (std::size_t i = 0; i < r.faults.size(); ++i) {
    const FaultReport& f = r.faults[i];
    o << (i ? ", " : "") << "{\"t0\": " << jnum(f.window.t0) << ", \"t1\": " << jnum(f.window.t1)
      << ", \"recovery_ok\": " << (f.recovery.ok ? "true" : "false")
      << ", \"recovery_frames\": " << f.recovery.recovery_frames
      << ", \"envelope_m\": " << jnum(f.recovery.envelope)
      << ", \"tracking_rate_within\": " << jnum(f.tracking_within.ok ? f.tracking_within.rate : NAN)
      << "}";
  }
  o << "],\n";
  if (r.has_ici && r.ici.ok) {
    o << "  \"ici\": " << jnum(r.ici.ici) << ",\n  \"ici_evaluated\": " << r.ici.evaluated
      << ",\n  \"mean_nees\": " << jnum(r.ici.mean_nees) << ",\n";
  } else {
    o << "  \"ici\": null,\n";
  }
  o << "  \"ati\": " << jnum(r.ati) << ",\n  \"fts\": " << jnum(r.fts) << ",\n";
  o << "  \"warnings\": [";
  for (std::size_t i = 0; i < r.warnings.size(); ++i) o << (i ? ", " : "") << jstr(r.warnings[i]);
  o << "]\n}\n";
  return o.str();
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam

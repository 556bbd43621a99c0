// The reference's module constants the kernels use; tests/test_compiled.py
// checks each against its Python original (the module exports them).
#pragma once

#include "numpy_like.hpp"

namespace fpm {

constexpr double kTieTolerance = 1e-12;                     // translational.TIE_TOLERANCE
constexpr double kArcEdgeTolerance = 1e-9;                  // translational.ARC_EDGE_TOLERANCE
constexpr double kHysteresisWindow = 15.0 * (kPi / 180.0);  // translational.HYSTERESIS_WINDOW
constexpr long kRecedeDirections = 72;                      // translational.RECEDE_DIRECTIONS
constexpr double kRecedeTolerance = 0.005;                  // translational.RECEDE_TOLERANCE
constexpr double kNarrowHysteresis = 0.2;                   // passage.NARROW_HYSTERESIS
constexpr double kRangeUnknown = 0.0;                       // rotational.RANGE_UNKNOWN
constexpr long kMinDirections = 36;                         // directions.MIN_DIRECTIONS
constexpr long kMaxDirections = 3600;                       // directions.MAX_DIRECTIONS
constexpr double kSeizedSpeed = 0.01;                       // wheel_step.SEIZED_SPEED
constexpr double kSeizedTurning = 0.05;                     // wheel_step.SEIZED_TURNING
constexpr long kStopped = 2;                                // wheel_step.STOPPED
constexpr double kPlanClearanceFloor = 0.5;                 // step.PLAN_CLEARANCE_FLOOR
constexpr double kJamTime = 2.0;                            // step.JAM_TIME
constexpr long kHeadingBins = 72;                           // heading_plan.HEADING_BINS
constexpr int kEvidenceHit = 3;                             // evidence.EVIDENCE_HIT
constexpr int kEvidenceMiss = 1;                            // evidence.EVIDENCE_MISS
constexpr int kEvidenceLimit = 12;                          // evidence.EVIDENCE_LIMIT
// The governor's status codes (safety.OK, SLOWED, STOPPED_OBSTACLE, STOPPED_STALE,
// STOPPED_BLACKOUT, ROTATION_HELD).
constexpr long kOk = 0, kSlowed = 1, kStoppedObstacle = 2, kStoppedStale = 3,
               kStoppedBlackout = 4, kRotationHeld = 5;

}  // namespace fpm

# Reliability figures a front-end attaches to a measurement. Fields that do not apply to a
# sensor keep their "not available" value (-1, or 0 for the eigenvalues and degeneracy).
int32 feature_count          # features / points used
int32 tracked_count          # features tracked from the previous frame
float64 inlier_ratio         # [0, 1]
float64 residual_rms         # [m] (LiDAR) or [px] (camera)
float64[6] hessian_eigenvalues  # ascending
float64 degeneracy           # 0 well constrained .. 1 fully degenerate
geometry_msgs/Vector3 degenerate_direction  # unit vector in the body frame, zero if none
float64 entropy              # [bits]
float64 illumination_mean    # mean intensity [0, 255]
float64 illumination_change  # change of the mean intensity to the previous frame
float64 blur                 # variance of the Laplacian (low: blurred)
float64 coverage             # share of image grid cells holding a feature [0, 1]
bool frozen                  # input identical to the previous one
int32 dropout_count          # inputs missed or dropped since the previous measurement
float64 saturated_share      # share of saturated pixels [0, 1] (glare; -1: n/a)

# The fusion's current weight for one sensor and the parts of its composite score S.
string sensor_id
float64 weight               # w_i, rescaled so that equal scores give 1
float64 score                # S_i, smoothed over the last K steps
float64 score_mahalanobis    # Mahalanobis innovation part
float64 score_entropy        # entropy / quality change part
float64 score_failure        # failure-flag part
float64 mutual_information   # cross-modal information with the other sensors [nats]
float64 mutual_information_floor  # the least a healthy sensor shows, from the covariances [nats] (-1: not known)
float64 complexity_beta      # covariance inflation gate beta in [0, 1]
bool gated                   # the last measurement was rejected by the innovation gate

#pragma once
// PID tuning rules on a fitted process model (local_model.hpp), each returning the ideal
// (parallel) form the PID layer uses: u = kp (e + 1/tau_i int e dt + tau_d de/dt).
//
// theta below is the model's dead time plus whatever the caller adds (the loop's input delay and
// half a sample for the zero-order hold, Skogestad 2003 section 6); tau_c (lambda) defaults to
// theta. For a self-regulating model (K, tau, theta):
//   simc-pi   kp = tau / (K (tau_c + theta)),  tau_i = min(tau, 4 (tau_c + theta))
//             (Skogestad, "Simple analytic rules for model reduction and PID controller tuning",
//             J. Process Control 13 (2003) 291-309, eq. (22)-(23));
//   simc-pid  the "improved SIMC" series PID for a FOPTD: Kc = (tau + theta/3) / (K (tau_c +
//   theta)),
//             tau_I = min(tau + theta/3, 4 (tau_c + theta)), tau_D = theta/3 (Grimholt and
//             Skogestad, "Optimal PI and PID control of first-order plus delay processes and
//             evaluation of the original and improved SIMC rules", J. Process Control 70 (2018)),
//             turned into the ideal form: kp = Kc f, tau_i = tau_I f, tau_d = tau_D / f with
//             f = 1 + tau_D / tau_I;
//   imc-pi    lambda tuning: kp = tau / (K (lambda + theta)), tau_i = tau (Dahlin 1968; Seborg et
//             al., Process Dynamics and Control, table 12.1);
//   imc-pid   IMC-PID with a first-order Pade delay: kp = (2 tau + theta) / (K (2 lambda + theta)),
//             tau_i = tau + theta/2, tau_d = tau theta / (2 tau + theta) (Rivera, Morari and
//             Skogestad, "Internal model control. 4. PID controller design", Ind. Eng. Chem.
//             Process Des. Dev. 25 (1986) 252-265, table I).
// For an integrating model (rate k, theta):
//   simc-pi, simc-pid   kp = 1 / (k (tau_c + theta)), tau_i = 4 (tau_c + theta), tau_d = 0
//                       (Skogestad 2003, eq. (24)-(25), no lag left to cancel);
//   imc-pi, imc-pid     kp = (2 lambda + theta) / (k (lambda + theta)^2), tau_i = 2 lambda + theta,
//                       tau_d = 0 (lambda tuning of an integrator plus delay).
// The sign of kp is the sign of the process gain, so where the gain changes sign so does kp.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gainsched/engine/design/local_model.hpp"
#include "gainsched/pid_law.hpp"

namespace gs::design {

enum class TuningRule { simc_pi, simc_pid, imc_pi, imc_pid };

/// "simc-pi", "simc-pid", "imc-pi", "imc-pid".
const char* to_string(TuningRule rule);
/// Every rule's name, in the order above (what `--rule` accepts).
std::vector<std::string> tuning_rule_names();
/// The inverse of to_string; ConfigError listing the rules for anything else.
TuningRule parse_tuning_rule(std::string_view name);
/// True for the rules with a derivative term.
bool has_derivative(TuningRule rule);

/// The gains of `rule` for `model` with total dead time `theta`. Throws ConfigError when the
/// model is `none`, has a zero gain, or when tau_c + theta is not positive (a model without dead
/// time needs an explicit tau_c).
PidGains tune(const ProcessModel& model, double theta, TuningRule rule,
              std::optional<double> tau_c);

}  // namespace gs::design

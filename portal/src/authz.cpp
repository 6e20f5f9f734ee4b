#include <armtrack/portal/authz.hpp>
#include <armtrack/qos/profiles.hpp>

namespace armtrack::portal {

Decision authorize(const Principal* who, Access access, const Target& target, Index& index) {
  switch (access) {
    case Access::kPublic:
      return Decision::kAllow;
    case Access::kSignedIn:
      return who ? Decision::kAllow : Decision::kUnauthenticated;
    case Access::kAdmin:
      if (!who) return Decision::kUnauthenticated;
      return who->account.role == Role::kAdmin ? Decision::kAllow : Decision::kForbidden;
    case Access::kPatient: {
      if (!who) return Decision::kUnauthenticated;
      if (!qos::valid_patient_code(target.patient)) return Decision::kNotFound;
      if (!index.is_assigned(who->account.id, target.patient)) return Decision::kNotFound;
      if (!target.session.empty() && !index.session(target.patient, target.session))
        return Decision::kNotFound;
      return Decision::kAllow;
    }
  }
  return Decision::kNotFound;  // an access level this function does not know: deny
}

}  // namespace armtrack::portal

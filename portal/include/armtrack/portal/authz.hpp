#pragma once
// THE authorization function of the portal. Every request passes through it (app.cpp's gate)
// before its handler runs; no handler checks access itself. Deny by default: a route declares what
// it needs, and anything not allowed here is refused.
#include <armtrack/portal/app.hpp>

#include <string>

namespace armtrack::portal {

/// What a route needs.
enum class Access {
  kPublic,    ///< anyone (the sign-in page, static assets)
  kSignedIn,  ///< any signed-in account (the patients list, which shows only assigned patients)
  kPatient,   ///< a signed-in account assigned to the route's patient (and the session is that patient's)
  kAdmin,     ///< a signed-in admin (accounts and assignments)
};

enum class Decision {
  kAllow,
  kUnauthenticated,  ///< 401: sign in first
  kForbidden,        ///< 403: signed in, but not an admin
  kNotFound,         ///< 404: not assigned, or no such patient or session (the same answer)
};

/// The patient and session a route is about (empty when none).
struct Target {
  std::string patient;
  std::string session;
};

/// Whether `who` (nullptr = not signed in) may use a route needing `access` on `target`.
/// A patient the account is not assigned to answers kNotFound exactly like one that does not
/// exist, and so does a session of another patient. Admins get no patient data unless assigned.
Decision authorize(const Principal* who, Access access, const Target& target, Index& index);

}  // namespace armtrack::portal

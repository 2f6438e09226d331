// The pages: /login (public), / (the job list), /jobs/ID (one job), /beds, /studies (the study
// list), /studies/ID (one study), and their scripts and styles under /static/NAME. A page
// without a session redirects to /login; a job's or study's page answers 400/403/404 as the
// API would, so a bad link fails at once.
#pragma once

#include "server/dashboard/access.hpp"
#include "server/dashboard/http.hpp"
#include "server/dashboard/static_pages.hpp"

namespace craterd::dashboard {

void AddPageRoutes(httplib::Server& server, const StaticPages& pages, Access& access);

}  // namespace craterd::dashboard

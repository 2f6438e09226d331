// cpp-httplib for the dashboard's files. httplib.h includes <resolv.h>, whose macro
// `_res` (the resolver's per-thread state) renames Eigen's parameters of that name in any
// header included after it; nothing here uses the resolver's state, so the macro goes.
#pragma once

#include <httplib.h>

#undef _res

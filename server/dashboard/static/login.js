// The form posts itself (no script needed); this only shows why a previous attempt failed.
"use strict";
if (new URLSearchParams(location.search).has("failed")) {
  document.getElementById("login-failed").hidden = false;
}

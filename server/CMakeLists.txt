# server: see README.md (later issues)

# client: see README.md (later issues)

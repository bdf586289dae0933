# The thin game client arrives with the client issue; see README.md.

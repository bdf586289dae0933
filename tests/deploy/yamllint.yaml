# yamllint rules for deploy/ (tests/deploy/check_deploy.py runs `yamllint --strict` with them):
# the defaults, with the project's 100-column lines and a `---` opening every document.
extends: default
rules:
  line-length:
    max: 100
  document-start:
    present: true
  comments:
    min-spaces-from-content: 1

# expect: at ./tests/window.: missing property .maxRmsErrorM.
tests:
  window:
    maxRmsErrorM: null

# expect: tests.window.seconds=10 must be less than tests.durationSeconds=10
tests:
  durationSeconds: 10
  window:
    seconds: 10

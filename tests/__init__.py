"""graspcli test suite: tests/<package>/test_<module>.py mirrors graspcli/; cli/ and e2e/ hold command-line and whole-run tests."""

# One folder per module under test; each folder's CMakeLists.txt registers its suites with
# imutester_add_test (labels unit, integration, gui).

# Each folder's suites share one precompiled header (imutester_test_pch).
imutester_add_subfolders()

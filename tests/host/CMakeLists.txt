# tests/host/: common/host's process-main helper (flags -> load -> run -> exit code).
hil_add_gtest(process_main_test
  SOURCES process_main_test.cpp
  LABELS unit
  LIBS hil_host)

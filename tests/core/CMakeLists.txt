softik_test(softik_core_test
  SOURCES csv_test.cc dataset_test.cc metrics_test.cc types_test.cc file_util_test.cc
          parallel_test.cc installed_headers_test.cc
  DEPS softik::core softik_testing)

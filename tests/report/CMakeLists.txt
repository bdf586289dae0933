smoke_add_test(report_test SOURCES report_test.cc LIBS smoke_report)

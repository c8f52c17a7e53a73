wavamr_add_test(test_io wavamr::io)

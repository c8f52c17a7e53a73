wavamr_add_test(test_amr wavamr::amr)

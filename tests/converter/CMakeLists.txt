wavamr_add_test(test_converter wavamr::io)
add_dependencies(test_converter wavamr)

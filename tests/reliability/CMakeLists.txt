# Soak and fault suites of issue #8 (docs/reliability.md): the full acquisition pipeline for a
# long simulated run, and each fault a link, a disk or a file can throw at it. The soak test
# keeps two cores busy (PROCESSORS 2); its COST (30 s in the release build, raised above
# tst_board_link's) starts it beside tst_procedurecli, which mostly waits.
imutester_add_test(tst_soak LABEL integration TIMEOUT 400 COST 40 PROCESSORS 2
                   LIBS imutester_acquisition imutester_streaming imutester_io)
imutester_add_test(tst_faults LABEL integration TIMEOUT 300 COST 10
                   LIBS imutester_acquisition imutester_io)
add_dependencies(tst_faults imutester-cli imutester-sim)

# tests/boards: the board loader against the shipped boards and a table of broken boards.
marvel_test(test_boards SOURCES test_board_loader.cpp DEPS marvel_boards LABELS unit)

name: nothing
frame: start

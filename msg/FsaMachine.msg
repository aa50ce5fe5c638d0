# The machine an fsa: skill runs, inside an FsaStructure: its file, start, outcomes and states.
string skill              # fsa:<file>, as the states that call it name it
string fsa                # the file it was read from
string start
string[] outcomes
FsaStateInfo[] states

string name
string skill
float64[] params
string[] outcomes         # transitions[i]: outcomes[i] -> targets[i]
string[] targets

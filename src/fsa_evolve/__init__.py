"""fsa_evolve: evolve finite state automata of robot skills, and Moore automata for swarms.

The core (this package minus ``fsa_evolve.ros`` and ``fsa_evolve.drake``) imports
neither rospy nor pydrake.
"""

__version__ = "0.1.0"

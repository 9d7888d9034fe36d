/* The lag of lag.c with a fifth variable, the parameter step_cost: the wall time in
 * seconds that each fmi2DoStep takes (slept), to model an expensive plant in the MPI
 * scaling bench. Packaged with slow.xml (model identifier "slow"). */
#define STEP_COST
#include "lag.c"

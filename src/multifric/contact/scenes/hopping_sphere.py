NAME='hopping_sphere'

# expect: missing property 'vehicles'
# A release controls at least one vehicle (null removes the key; {} would merge with the default uav1).
vehicles: null

# A planning problem over the landmarks of a scene.
string name
Landmark[] objects          # every landmark the problem mentions, with its type
Predicate[] init            # facts true initially (closed world: everything else is false)
Predicate[] goal            # facts that must hold at the end; negated = must be false

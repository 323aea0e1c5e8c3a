(define (domain iRoPro)
(:requirements :typing :strips)
(:types
element
position - element
object - element
cube - object
base - object
roof - object )

(:predicates
(clear ?e - element)
(thin ?e - element)
(flat ?e - element)
(on ?obj2 - object ?obj1 - element)
(stackable ?obj2 - object ?obj1 - element)
)

(:action move-vacuum
:parameters (?obj - object ?fromLoc - element ?toLoc - element)
:precondition (and (on ?obj ?fromLoc)
(clear ?toLoc)
(not (clear ?fromLoc))
(flat ?obj)
(stackable ?obj ?toLoc)
(clear ?obj) )
:effect (and (on ?obj ?toLoc)
(not(clear ?toLoc))
(clear ?fromLoc)
(not(on ?obj ?fromLoc)) )
)

(:action move-grip
:parameters (?obj - object ?fromLoc - element ?toLoc - element)
:precondition (and (on ?obj ?fromLoc)
(clear ?toLoc)
(not(clear ?fromLoc))
(thin ?obj)
(stackable ?obj ?toLoc)
(clear ?obj) )
:effect (and (on ?obj ?toLoc)
(not(clear ?toLoc))
(clear ?fromLoc)
(not(on ?obj ?fromLoc)) )
)

(:action side-pp
:parameters (?obj - object ?fromLoc - element ?toLoc - element)
:precondition (and (on ?obj ?fromLoc)
(clear ?toLoc)
(thin ?obj)
(stackable ?obj ?fromLoc)
(not(clear ?obj)) )
:effect (and (on ?obj ?toLoc)
(not(clear ?fromLoc))
(clear ?fromLoc)
(not(on ?obj ?fromLoc)) )
)
)

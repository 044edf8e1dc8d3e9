/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

Namespace
    Foam::checkedRead

Description
    Reading DruckerPragerCap's coefficients with a check of their range:
    getCheck and getCheckOrDefault of a dictionary with a predicate that, on
    a value out of range, stops with a one-line FatalIOError naming the
    keyword, the value and what was expected (the message of getCheck itself
    does not name them). Shared by DruckerPragerCap, muIFriction and
    powderPhase. The tests are std::function<bool(scalar)>, the type of
    predicates::scalars::unary (scalarPredicates.H, whose operator<< is not
    inline and so may be included by one translation unit only), or the
    lambdas below.

SourceFiles
    checkedRead.H (header only)

\*---------------------------------------------------------------------------*/

#ifndef checkedRead_H
#define checkedRead_H

#include "dictionary.H"
#include "Enum.H"

#include <cmath>
#include <functional>
#include <string>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace checkedRead
{

//- The predicate of dictionary::getCheck for the keyword key of dict: true
//- where the value is finite and passes test; otherwise a one-line
//- FatalIOError naming the keyword, the value and what was expected
template<class Type>
std::function<bool(const Type&)> expect
(
    const dictionary& dict,
    const word& key,
    const std::function<bool(const Type&)>& test,
    const std::string& expected
)
{
    return [&dict, key, test, expected](const Type& value)
    {
        if (!std::isfinite(value) || !test(value))
        {
            FatalIOErrorInFunction(dict)
                << "DruckerPragerCap: keyword " << key << " = " << value
                << " is out of range: expected " << expected.c_str()
                << exit(FatalIOError);
        }
        return true;
    };
}


//- A test of a scalar value
typedef std::function<bool(scalar)> test;


//- getCheck of a scalar, with the predicate expect
inline scalar getChecked
(
    const dictionary& dict,
    const word& key,
    const test& valueTest,
    const std::string& expected
)
{
    return dict.getCheck<scalar>
    (
        key,
        expect<scalar>(dict, key, valueTest, expected)
    );
}


//- getCheckOrDefault of a scalar, with the predicate expect
inline scalar getCheckedOrDefault
(
    const dictionary& dict,
    const word& key,
    const scalar deflt,
    const test& valueTest,
    const std::string& expected
)
{
    return dict.getCheckOrDefault<scalar>
    (
        key,
        deflt,
        expect<scalar>(dict, key, valueTest, expected)
    );
}


//- The test of a scalar in (0, upper]
inline test fraction(const scalar upper)
{
    return [upper](scalar x){ return x > 0 && x <= upper; };
}


//- The test of a scalar > lower
inline test above(const scalar lower)
{
    return [lower](scalar x){ return x > lower; };
}


//- The test of a scalar >= lower
inline test atLeast(const scalar lower)
{
    return [lower](scalar x){ return x >= lower; };
}


//- The test of a scalar in [lower, upper)
inline test within(const scalar lower, const scalar upper)
{
    return [lower, upper](scalar x){ return x >= lower && x < upper; };
}


//- The test of any (finite) scalar
inline test finite()
{
    return [](scalar){ return true; };
}


//- An enumerated keyword, deflt where absent; a name not in names stops with
//- a one-line FatalIOError listing the names
template<class EnumType>
EnumType getEnum
(
    const dictionary& dict,
    const word& key,
    const Enum<EnumType>& names,
    const EnumType deflt
)
{
    return names.get
    (
        dict.getCheckOrDefault<word>
        (
            key,
            names[deflt],
            [&dict, &names, key](const word& name)
            {
                if (!names.found(name))
                {
                    FatalIOErrorInFunction(dict)
                        << "DruckerPragerCap: keyword " << key << " = " << name
                        << " is unknown: expected one of "
                        << names.sortedToc() << exit(FatalIOError);
                }
                return true;
            }
        )
    );
}

} // End namespace checkedRead
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
